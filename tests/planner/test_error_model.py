"""The simulated planner-error model: seeded, per generated task, charged like real retries."""

from __future__ import annotations

from dataclasses import replace

import pytest

from roboassist_vla.planner.agent_step import RoboAssistAgent
from roboassist_vla.planner.backends.base import PlanRequest
from roboassist_vla.planner.backends.config import BackendConfig, make_backend
from roboassist_vla.planner.backends.deterministic import DeterministicBackend
from roboassist_vla.planner.backends.error_model import ErrorInjectingBackend, PlannerErrorModel
from roboassist_vla.planner.backends.prompt import build_messages, plan_json, rejection_message
from roboassist_vla.planner.backends.tokens import TokenCounter
from roboassist_vla.planner.exceptions import BackendFailure, PlanValidationError
from roboassist_vla.planner.human_track import HumanTrack
from roboassist_vla.planner.memory import Requirement
from roboassist_vla.planner.skills import default_skill_library
from roboassist_vla.planner.symbolic_episode import SymbolicEpisodeConfig, draw_episode, run_episode
from roboassist_vla.planner.workflow_knowledge import Procedure, default_workflow

from .conftest import start_world


def _request(procedure: Procedure, n_needs: int, trigger: str = "test") -> PlanRequest:
    return PlanRequest(
        "residual",
        trigger,
        start_world(procedure),
        tuple(Requirement.from_need(n) for n in procedure.needs[:n_needs]),
        (),
        HumanTrack(),
        (),
        default_skill_library(),
    )


def test_off_by_default_and_identical_to_the_inner_backend(excision: Procedure) -> None:
    assert not PlannerErrorModel().enabled
    assert isinstance(make_backend(BackendConfig()), DeterministicBackend)
    request = _request(excision, 3)
    inner = DeterministicBackend()
    wrapped = ErrorInjectingBackend(inner, PlannerErrorModel(p_task=1e-12))
    a, b = inner.plan(request), wrapped.plan(request)
    assert a.tasks == b.tasks and b.attempts == 1
    assert wrapped.account(request, b) == inner.account(request, a)


def test_rejection_rate_grows_with_the_number_of_generated_tasks(excision: Procedure) -> None:
    p = 0.05
    backend = ErrorInjectingBackend(DeterministicBackend(), PlannerErrorModel(p_task=p, max_attempts=50))
    for n_needs in (1, 4):
        requests = [_request(excision, n_needs, f"trigger {i}") for i in range(200)]
        results = [backend.plan(r) for r in requests]
        n_tasks = len(results[0].tasks)
        rejected = sum(r.attempts > 1 for r in results) / len(results)
        expected = 1 - (1 - p) ** n_tasks
        assert abs(rejected - expected) < 4 * (expected * (1 - expected) / len(results)) ** 0.5 + 0.01
    # Seeded: the same request meets the same errors; another seed draws others.
    assert [backend.plan(r).attempts for r in requests[:50]] == [
        backend.plan(r).attempts for r in requests[:50]
    ]
    other = ErrorInjectingBackend(
        DeterministicBackend(), PlannerErrorModel(p_task=p, max_attempts=50, seed=1)
    )
    assert [backend.plan(r).attempts for r in requests] != [other.plan(r).attempts for r in requests]


def test_a_retry_costs_the_llm_backends_message_sequence(excision: Procedure) -> None:
    inner = DeterministicBackend()
    backend = ErrorInjectingBackend(inner, PlannerErrorModel(p_task=0.05, max_attempts=20))
    trigger = next(f"t{i}" for i in range(500) if backend.plan(_request(excision, 4, f"t{i}")).attempts == 2)
    request = _request(excision, 4, trigger)
    result = backend.plan(request)
    first = inner.account(request, inner.plan(request))
    usage = result.usage
    assert usage is not None
    # Attempt 2 is sent the first prompt, the rejected reply and the rejection naming the wrong task:
    # the message sequence OpenAIChatBackend sends; the wrong reply is as long as the right one.
    reply = {"role": "assistant", "content": plan_json(result.tasks, result.blocked)}
    counter = TokenCounter()
    candidates = {
        counter.count_messages(
            [
                *build_messages(request),
                reply,
                rejection_message(PlanValidationError(i, "skill", f"{t.skill} precondition fails")),
            ]
        )
        for i, t in enumerate(result.tasks)
    }
    assert usage.input_tokens - first.input_tokens in candidates
    assert usage.output_tokens == 2 * first.output_tokens
    # On a prefix-caching server the first attempt's whole prompt is a cached prefix of the retry.
    assert usage.cached_input_tokens == first.cached_input_tokens + first.input_tokens


def test_exhausted_attempts_fail_with_their_tokens_and_abort_the_trial(excision: Procedure) -> None:
    backend = ErrorInjectingBackend(DeterministicBackend(), PlannerErrorModel(p_task=0.999, max_attempts=2))
    with pytest.raises(BackendFailure) as err:
        backend.plan(_request(excision, 2))
    assert err.value.attempts == 2 and err.value.input_tokens > 0 and err.value.output_tokens > 0
    config = SymbolicEpisodeConfig()
    spec = draw_episode(0, config, default_workflow())
    result = run_episode(RoboAssistAgent(spec.procedure, backend), 0, config)
    assert not result.success and "agent aborted" in result.failure
    assert result.planning_calls[0].attempts == 2


def test_errors_cost_tokens_and_latency_in_episodes() -> None:
    config, wf = SymbolicEpisodeConfig(), default_workflow()
    errors = PlannerErrorModel(p_task=0.05, max_attempts=10)
    extra_tokens, extra_time = 0, 0.0
    for seed in range(4):
        spec = draw_episode(seed, config, wf)
        clean = run_episode(RoboAssistAgent(spec.procedure), seed, config, wf)
        noisy = run_episode(
            RoboAssistAgent(spec.procedure, make_backend(BackendConfig(), errors)), seed, config, wf
        )
        extra_tokens += sum(c.tokens for c in noisy.planning_calls) - sum(
            c.tokens for c in clean.planning_calls
        )
        extra_time += sum(map(config.planning_time, noisy.planning_calls)) - sum(
            map(config.planning_time, clean.planning_calls)
        )
        assert any(c.attempts > 1 for c in noisy.planning_calls) or seed < 3
    assert extra_tokens > 0 and extra_time > 0


def test_error_model_config_is_checked() -> None:
    with pytest.raises(ValueError, match="p_task"):
        PlannerErrorModel(p_task=1.0)
    with pytest.raises(ValueError, match="max_attempts"):
        PlannerErrorModel(max_attempts=0)
    with pytest.raises(ValueError, match="p_task"):
        make_backend(BackendConfig(type="llm"), PlannerErrorModel(p_task=0.1))
    with pytest.raises(ValueError, match=r"backend\.type"):
        BackendConfig(type="gpt")
    assert replace(PlannerErrorModel(), p_task=0.2).enabled


def test_backend_flags_build_the_llm_backend() -> None:
    from roboassist_vla.planner.backends.llm_openai import OpenAIChatBackend

    backend = make_backend(
        BackendConfig(type="llm", base_url="http://127.0.0.1:9/v1", model="m", timeout_s=2.0)
    )
    assert isinstance(backend, OpenAIChatBackend)
    assert (backend.config.base_url, backend.config.model, backend.config.timeout_s) == (
        "http://127.0.0.1:9/v1",
        "m",
        2.0,
    )
    with pytest.raises(ValueError, match="base_url"):
        BackendConfig(type="llm", base_url="ftp://x")
