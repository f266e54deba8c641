"""The OpenAI-compatible backend against a real HTTP server on 127.0.0.1 with scripted replies."""

from __future__ import annotations

import json
import threading
import time
from collections.abc import Iterator
from dataclasses import replace
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

import pytest

from roboassist_vla.planner.agent_step import RoboAssistAgent
from roboassist_vla.planner.backends.base import PlanRequest
from roboassist_vla.planner.backends.deterministic import DeterministicBackend
from roboassist_vla.planner.backends.llm_openai import OpenAIChatBackend, OpenAIChatConfig
from roboassist_vla.planner.backends.prompt import plan_json, prompt_skills
from roboassist_vla.planner.exceptions import BackendFailure
from roboassist_vla.planner.human_track import HumanTrack
from roboassist_vla.planner.memory import Requirement
from roboassist_vla.planner.observations import Observations
from roboassist_vla.planner.skills import default_skill_library
from roboassist_vla.planner.workflow_knowledge import Procedure
from roboassist_vla.planner.world_state import WorldState

from .conftest import start_world


class ScriptedServer:
    """Chat-completions endpoint replying from a script: ("plan", text) | ("status", code) | ("sleep", s)."""

    def __init__(self) -> None:
        self.script: list[tuple[str, object]] = []
        self.requests: list[dict[str, object]] = []
        self.headers: list[dict[str, str]] = []
        #: When set, replies report ``usage.prompt_tokens_details.cached_tokens`` (prompt-cache hits).
        self.cached_tokens: int | None = None
        outer = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, *args: object) -> None:
                pass

            def do_POST(self) -> None:
                body = json.loads(self.rfile.read(int(self.headers["Content-Length"])))
                outer.requests.append(body)
                outer.headers.append(dict(self.headers))
                kind, value = outer.script.pop(0) if outer.script else ("status", 503)
                if self.path != "/v1/chat/completions":
                    kind, value = "status", 404
                if kind == "sleep":
                    time.sleep(float(value))  # type: ignore[arg-type]
                    kind, value = "plan", '{"tasks": []}'
                if kind == "status":
                    self.send_response(int(value))  # type: ignore[call-overload]
                    self.end_headers()
                    return
                reply = {
                    "id": "chatcmpl-test",
                    "object": "chat.completion",
                    "choices": [
                        {
                            "index": 0,
                            "message": {"role": "assistant", "content": value},
                            "finish_reason": "stop",
                        }
                    ],
                    "usage": {
                        "prompt_tokens": 100 + len(outer.requests),
                        "completion_tokens": 20,
                        "total_tokens": 0,
                    },
                }
                if outer.cached_tokens is not None:
                    reply["usage"]["prompt_tokens_details"] = {"cached_tokens": outer.cached_tokens}  # type: ignore[index]
                data = json.dumps(reply).encode()
                try:
                    self.send_response(200)
                    self.send_header("Content-Type", "application/json")
                    self.send_header("Content-Length", str(len(data)))
                    self.end_headers()
                    self.wfile.write(data)
                except (BrokenPipeError, ConnectionResetError):
                    pass  # the client timed out and hung up

        self.httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.url = f"http://127.0.0.1:{self.httpd.server_address[1]}/v1"
        self.thread = threading.Thread(
            target=self.httpd.serve_forever, kwargs={"poll_interval": 0.02}, daemon=True
        )

    def __enter__(self) -> ScriptedServer:
        self.thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.httpd.shutdown()
        self.httpd.server_close()


@pytest.fixture
def server() -> Iterator[ScriptedServer]:
    with ScriptedServer() as srv:
        yield srv


@pytest.fixture
def request_(excision: Procedure) -> PlanRequest:
    needs = excision.needs[:2]
    return PlanRequest(
        "residual",
        "test",
        start_world(excision),
        tuple(Requirement.from_need(n) for n in needs),
        (),
        HumanTrack(),
        (),
        default_skill_library(),
    )


def _backend(server: ScriptedServer, **kw: object) -> OpenAIChatBackend:
    return OpenAIChatBackend(OpenAIChatConfig(base_url=server.url, model="test-model", timeout_s=0.5, **kw))  # type: ignore[arg-type]


def _good(request: PlanRequest) -> str:
    return plan_json(DeterministicBackend().plan(request).tasks)


def test_good_plan_is_validated_and_usage_read(
    server: ScriptedServer, request_: PlanRequest, monkeypatch
) -> None:
    monkeypatch.setenv("ROBOASSIST_TEST_KEY", "sk-local")
    server.script = [("plan", _good(request_))]
    result = _backend(server, api_key_env="ROBOASSIST_TEST_KEY").plan(request_)
    assert result.tasks == DeterministicBackend().plan(request_).tasks
    assert (result.usage.input_tokens, result.usage.output_tokens, result.attempts) == (101, 20, 1)
    body = server.requests[0]
    assert body["model"] == "test-model" and body["messages"][0]["role"] == "system"
    schema = body["response_format"]["json_schema"]["schema"]
    skills = {alt["properties"]["skill"]["const"] for alt in schema["properties"]["tasks"]["items"]["anyOf"]}
    # The schema lists the part of K the requested requirements can use.
    assert skills == set(prompt_skills(request_).names) < set(default_skill_library().names)
    assert {f"grasp_{r.obj}" for r in request_.requirements} <= skills
    assert server.headers[0]["Authorization"] == "Bearer sk-local"


@pytest.mark.parametrize(
    "bad",
    [
        "this is not JSON {",
        '{"tasks": [{"skill": "teleport", "params": {}, "requirement": null, "role": "prepare"}]}',
        '{"tasks": [{"skill": "navigate", "params": {"target": "moon"},'
        ' "requirement": null, "role": "prepare"}]}',
        # Parses, but grasps from where the robot is not: the precondition check rejects it.
        '{"tasks": [{"skill": "grasp_gauze", "params": {"hand": "right", "site": "sterile_table"},'
        ' "requirement": null, "role": "prepare"}]}',
    ],
    ids=["invalid-json", "unknown-skill", "bad-parameter", "unmet-precondition"],
)
def test_bad_reply_is_retried_with_feedback(server: ScriptedServer, request_: PlanRequest, bad: str) -> None:
    server.script = [("plan", bad), ("plan", _good(request_))]
    result = _backend(server).plan(request_)
    assert result.attempts == 2 and result.usage.input_tokens == 101 + 102
    retry = server.requests[1]["messages"]
    assert retry[-2] == {"role": "assistant", "content": bad}
    assert retry[-1]["content"].startswith("Your plan was rejected")


def test_blocked_requirement_is_accepted_only_when_named(
    server: ScriptedServer, request_: PlanRequest, excision: Procedure
) -> None:
    sites = excision.initial_object_sites()
    del sites["bottle"]  # the second requirement's object is nowhere
    missing = replace(request_, start_state=WorldState.from_layout("standby", sites))
    expected = DeterministicBackend().plan(missing)
    assert expected.blocked == "preparation.bottle"
    partial = plan_json(expected.tasks)  # stops early without saying why: rejected
    server.script = [("plan", partial), ("plan", plan_json(expected.tasks, expected.blocked))]
    result = _backend(server).plan(missing)
    assert result.attempts == 2 and result.blocked == "preparation.bottle" and result.tasks == expected.tasks
    assert "must be exactly" in server.requests[1]["messages"][-1]["content"]


def test_unknown_skill_everywhere_fails_clearly(server: ScriptedServer, request_: PlanRequest) -> None:
    bad = '{"tasks": [{"skill": "teleport", "params": {}, "requirement": null, "role": "prepare"}]}'
    server.script = [("plan", bad)] * 3
    with pytest.raises(BackendFailure) as err:
        _backend(server, max_attempts=3).plan(request_)
    assert err.value.attempts == 3 and len(server.requests) == 3
    assert all("unknown skill 'teleport'" in e for e in err.value.errors)
    assert err.value.input_tokens == 101 + 102 + 103


def test_timeout_then_success(server: ScriptedServer, request_: PlanRequest) -> None:
    server.script = [("sleep", 1.5), ("plan", _good(request_))]
    result = _backend(server).plan(request_)
    assert result.attempts == 2


def test_http_500_exhausts_attempts(server: ScriptedServer, request_: PlanRequest) -> None:
    server.script = [("status", 500)] * 2
    with pytest.raises(BackendFailure) as err:
        _backend(server, max_attempts=2).plan(request_)
    assert err.value.errors == ("HTTP 500", "HTTP 500")
    assert "failed after 2 attempt(s)" in str(err.value)


def test_timeouts_exhaust_attempts(server: ScriptedServer, request_: PlanRequest) -> None:
    server.script = [("sleep", 1.0)] * 2
    with pytest.raises(BackendFailure) as err:
        _backend(server, max_attempts=2).plan(request_)
    assert all("timeout" in e for e in err.value.errors)


def test_failed_llm_plan_never_reaches_the_executor(server: ScriptedServer, excision: Procedure) -> None:
    server.script = [("plan", "not json")] * 2
    agent = RoboAssistAgent(excision, backend=_backend(server, max_attempts=2))
    result = agent.step(agent.initial_state(start_world(excision)), Observations(0.0))
    assert result.commands == () and result.state.tasks == ()
    assert result.state.aborted is not None and "failed after 2 attempt(s)" in result.state.aborted
    (call,) = result.planning
    assert call.attempts == 2 and call.input_tokens == 101 + 102


def test_agent_runs_on_llm_plans(server: ScriptedServer, excision: Procedure) -> None:
    agent = RoboAssistAgent(excision)
    first = agent.step(agent.initial_state(start_world(excision)), Observations(0.0))
    reply = plan_json(tuple(_planned(t) for t in first.state.tasks))
    server.script = [("plan", reply)]
    llm_agent = RoboAssistAgent(excision, backend=_backend(server))
    result = llm_agent.step(llm_agent.initial_state(start_world(excision)), Observations(0.0))
    assert [t.skill for t in result.state.tasks] == [t.skill for t in first.state.tasks]
    assert result.commands[0].task.skill == "navigate"
    assert result.planning[0].input_tokens == 101  # read from the server's usage field


def test_config_validation_names_the_field() -> None:
    with pytest.raises(ValueError, match="base_url"):
        OpenAIChatConfig(base_url="127.0.0.1:8000")
    with pytest.raises(ValueError, match="max_attempts"):
        OpenAIChatConfig(max_attempts=0)


def _planned(task):
    from roboassist_vla.planner.backends.base import PlannedTask

    return PlannedTask(task.skill, task.params, task.requirement_id, task.role)


def test_prompt_cache_hits_are_read_from_usage(server: ScriptedServer, request_: PlanRequest) -> None:
    """vLLM/OpenAI report cached prompt tokens in usage.prompt_tokens_details; they stay a subset of
    the input tokens, which still all count."""
    server.cached_tokens = 64
    server.script = [("plan", _good(request_))]
    usage = _backend(server).plan(request_).usage
    assert (usage.input_tokens, usage.cached_input_tokens, usage.output_tokens) == (101, 64, 20)
    server.cached_tokens = 10_000  # a server over-reporting is clipped to the prompt
    server.script = [("plan", _good(request_))]
    assert _backend(server).plan(request_).usage.cached_input_tokens == 102
    server.cached_tokens = None
    server.script = [("plan", _good(request_))]
    assert _backend(server).plan(request_).usage.cached_input_tokens == 0
