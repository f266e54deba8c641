"""A local OpenAI-compatible chat-completions server that plans with the deterministic planner.

It reads the planning context exactly as an LLM would receive it (the user message's JSON: the
state facts, the requirements, the listed skills), rebuilds the request from that text alone,
answers with the deterministic planner's JSON reply, and reports ``usage`` counted with the
offline tokenizer. ``decode_s_per_token`` and ``overhead_s`` make it take time like a served
model (sleeping per output token and per request), so ``roboassist plan-bench
--backend.type=llm --latency.source=measured`` can be exercised end to end on a machine without
a model: it checks the HTTP path, the measured-latency accounting and that nothing the planner
needs is missing from the prompt. With a real server (vLLM, llama.cpp, Ollama) the same flags
measure that server instead.

    server = ReferencePlanServer(decode_s_per_token=0.002).start()
    ... --backend.base_url={server.base_url} ...
    server.stop()
"""

from __future__ import annotations

import json
import threading
import time
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

from roboassist_vla.planner.backends.base import PlanRequest
from roboassist_vla.planner.backends.deterministic import DeterministicBackend
from roboassist_vla.planner.backends.prompt import plan_json, planning_state_from_json
from roboassist_vla.planner.backends.tokens import TokenCounter
from roboassist_vla.planner.human_track import HumanTrack
from roboassist_vla.planner.memory import Requirement
from roboassist_vla.planner.skills import default_skill_library
from roboassist_vla.planner.workflow_knowledge import DeliveryMode


def request_from_prompt(messages: list[dict[str, str]]) -> PlanRequest:
    """The plan request a reader of the prompt alone can reconstruct (the last user message's JSON)."""
    context = json.loads(next(m["content"] for m in reversed(messages) if m["role"] == "user"))
    requirements = tuple(
        Requirement(r["id"], r["object"], DeliveryMode(r["mode"]), tuple(r["gated_by"]), 0)
        for r in context["requirements"]
    )
    return PlanRequest(
        "server", str(context.get("trigger", "")), planning_state_from_json(context["state"]), requirements,
        (), HumanTrack(), tuple(context.get("history", ())), default_skill_library(),
    )  # fmt: skip


@dataclass
class ReferencePlanServer:
    """The server on ``host``:``port`` (0 ⇒ a free port), one thread per connection."""

    decode_s_per_token: float = 0.0
    overhead_s: float = 0.0
    host: str = "127.0.0.1"
    port: int = 0
    requests: int = field(default=0, init=False)
    _server: ThreadingHTTPServer | None = field(default=None, init=False, repr=False)

    @property
    def base_url(self) -> str:
        assert self._server is not None, "start() the server first"
        return f"http://{self.host}:{self._server.server_address[1]}/v1"

    def reply(self, body: dict[str, object]) -> dict[str, object]:
        """The chat-completion answer to one request body."""
        messages = body["messages"]
        assert isinstance(messages, list)
        request = request_from_prompt(messages)
        result = DeterministicBackend().plan(request)
        content = plan_json(result.tasks, result.blocked)
        counter = TokenCounter()
        usage = {
            "prompt_tokens": counter.count_messages(messages),
            "completion_tokens": counter.count(content),
        }
        time.sleep(self.overhead_s + self.decode_s_per_token * usage["completion_tokens"])
        return {
            "id": f"chatcmpl-ref-{self.requests}",
            "object": "chat.completion",
            "model": str(body.get("model", "reference")),
            "choices": [
                {"index": 0, "message": {"role": "assistant", "content": content}, "finish_reason": "stop"}
            ],
            "usage": {**usage, "total_tokens": usage["prompt_tokens"] + usage["completion_tokens"]},
        }

    def start(self) -> ReferencePlanServer:
        outer = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, *args: object) -> None:
                pass

            def do_POST(self) -> None:
                if self.path.rstrip("/") != "/v1/chat/completions":
                    self.send_error(404)
                    return
                outer.requests += 1
                try:
                    data = json.dumps(
                        outer.reply(json.loads(self.rfile.read(int(self.headers["Content-Length"]))))
                    ).encode()
                except (KeyError, ValueError, TypeError) as err:
                    self.send_error(400, str(err))
                    return
                self.send_response(200)
                self.send_header("Content-Type", "application/json")
                self.send_header("Content-Length", str(len(data)))
                self.end_headers()
                self.wfile.write(data)

        self._server = ThreadingHTTPServer((self.host, self.port), Handler)
        threading.Thread(target=self._server.serve_forever, daemon=True).start()
        return self

    def stop(self) -> None:
        if self._server is not None:
            self._server.shutdown()
            self._server.server_close()
            self._server = None
