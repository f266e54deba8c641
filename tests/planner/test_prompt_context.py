"""What each method sends: the retained prefix by reference, the same representation for residual and
FullReplan, and the static system prompt counted as cached input (beside, never instead of, the
paper's post-update token count)."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import pytest

from roboassist_vla.eval.statistics import paired_ratio
from roboassist_vla.planner.agent_step import RoboAssistAgent
from roboassist_vla.planner.backends.base import PlanRequest, PlanResult
from roboassist_vla.planner.backends.deterministic import DeterministicBackend
from roboassist_vla.planner.backends.prompt import build_messages, context_json, id_ranges, system_prompt
from roboassist_vla.planner.backends.tokens import TokenCounter, TokenUsage
from roboassist_vla.planner.baselines.full_replan import full_replan_agent
from roboassist_vla.planner.baselines.reactive_agent import ReactiveAgent
from roboassist_vla.planner.divergence_point import prefix_end_state
from roboassist_vla.planner.human_track import HumanTrack
from roboassist_vla.planner.memory import Requirement
from roboassist_vla.planner.observations import Observations
from roboassist_vla.planner.robot_task import TaskRole
from roboassist_vla.planner.skills import default_skill_library
from roboassist_vla.planner.symbolic_episode import SymbolicEpisodeConfig, draw_episode, run_episode
from roboassist_vla.planner.workflow_knowledge import Procedure, default_workflow

from .conftest import start_world

WF = default_workflow()
CONFIG = SymbolicEpisodeConfig()


class SpyBackend(DeterministicBackend):
    """The deterministic backend, keeping every request it was asked to plan."""

    def __init__(self) -> None:
        super().__init__()
        self.requests: list[PlanRequest] = []

    def plan(self, request: PlanRequest) -> PlanResult:
        self.requests.append(request)
        return super().plan(request)


@dataclass
class CaptureUpdate:
    """Runs RoboAssist and keeps (state, observations) of the cycle that replans for the update."""

    agent: RoboAssistAgent
    seen: bool = False
    captured: tuple[object, Observations] | None = None
    method: str = field(init=False, default="residual")

    def initial_state(self, world, time: float = 0.0):  # type: ignore[no-untyped-def]
        return self.agent.initial_state(world, time)

    def step(self, state, obs: Observations):  # type: ignore[no-untyped-def]
        self.seen |= bool(obs.updates)
        result = self.agent.step(state, obs)
        if self.seen and result.planning and self.captured is None:
            self.captured = (state, obs)
        return result


def _update_cycles(n: int):
    """(residual request, FullReplan request) of the update cycle on identical inputs, for seeds 0..n-1."""
    out = []
    for seed in range(n):
        spec = draw_episode(seed, CONFIG, WF)
        capture = CaptureUpdate(RoboAssistAgent(spec.procedure))
        run_episode(capture, seed, CONFIG, WF)  # type: ignore[arg-type]
        if capture.captured is None:
            continue
        state, obs = capture.captured
        res_b, full_b = SpyBackend(), SpyBackend()
        RoboAssistAgent(spec.procedure, backend=res_b).step(state, obs)  # type: ignore[arg-type]
        full_replan_agent(spec.procedure, backend=full_b).step(state, obs)  # type: ignore[arg-type]
        if res_b.requests and full_b.requests:
            out.append((obs, res_b.requests[0], full_b.requests[0]))
    return out


def _delivers(request: PlanRequest) -> list[str]:
    return [t.requirement_id for t in request.retained if t.role is TaskRole.DELIVER and t.requirement_id]


def test_id_ranges() -> None:
    assert id_ranges(["t3", "t4", "t5", "t9", "t11", "t12"]) == "t3-t5,t9,t11-t12"
    assert id_ranges(["t7"]) == "t7"
    assert id_ranges([]) == ""
    assert id_ranges(["t1", "deliver_cup", "t2", "t4"]) == "t1,deliver_cup,t2,t4"


def test_retained_prefix_is_referenced_by_id_and_its_effects_are_the_start_state() -> None:
    cycles = _update_cycles(12)
    residual_keeps = [(o, r) for o, r, _ in cycles if len(r.retained) > 1]
    assert residual_keeps, "no update cycle in which residual replanning retained pending tasks"
    for obs, request in residual_keeps:
        ctx = context_json(request)
        retained = ctx["retained"]
        assert isinstance(retained, dict)
        assert set(retained) == {"tasks", "delivers"}
        assert retained["delivers"] == _delivers(request)
        # Every retained task is named (ranges expand to exactly the retained ids) ...
        named: list[str] = []
        for part in str(retained["tasks"]).split(","):
            lo, _, hi = part.partition("-")
            named += [f"t{i}" for i in range(int(lo[1:]), int((hi or lo)[1:]) + 1)]
        assert named == [t.task_id for t in request.retained]
        # ... but not re-described: its skills and parameters reach the planner only as their
        # expected effects, folded into the start state.
        assert obs.world is not None  # the episode reports the revalidated state every cycle
        assert request.start_state == prefix_end_state(request.retained, obs.world)
        for task in request.retained:
            assert task.skill not in str(ctx["retained"])


def test_residual_and_full_replan_share_one_representation() -> None:
    """Same state, same observations: one prompt builder; the requests differ only in where
    regeneration starts (k*) and where it stops (residual's kept tail after the window)."""
    cycles = _update_cycles(30)
    same = [(r, f) for _, r, f in cycles if len(r.retained) == len(f.retained) and not r.kept_after]
    later = [(r, f) for _, r, f in cycles if len(r.retained) > len(f.retained) or r.kept_after]
    assert later
    for res, full in same:
        # k* at the first pending task and no tail kept: both regenerate the same tasks from the same context.
        assert build_messages(res) == build_messages(full)
    for _, res, full in cycles:
        assert build_messages(res)[0] == build_messages(full)[0]  # one static system prompt for both
        assert res.track == full.track
        assert not full.kept_after  # FullReplan regenerates every pending task
        # Both cover the same open requirements in the same order: residual's prefix delivers some,
        # its window others, its kept tail the rest.
        kept = [t.requirement_id for t in res.kept_after if t.role is TaskRole.DELIVER]
        assert _delivers(res) + [r.req_id for r in res.requirements] + kept == _delivers(full) + [
            r.req_id for r in full.requirements
        ]
        if [r.req_id for r in res.requirements] == [r.req_id for r in full.requirements]:
            assert res.history == full.history  # one history rule: records of the requested requirements
    for res, full in later:
        assert len(res.requirements) <= len(full.requirements)
        assert {g for r in res.requirements for g in r.gated_by} <= {
            g for r in full.requirements for g in r.gated_by
        }


def _request(procedure: Procedure, cached: bool) -> PlanRequest:
    return PlanRequest(
        "residual",
        "test",
        start_world(procedure),
        tuple(Requirement.from_need(n) for n in procedure.needs[:2]),
        (),
        HumanTrack(),
        (),
        default_skill_library(),
        prefix_cached=cached,
    )


def test_deterministic_backend_counts_the_system_prompt_as_cached_once_warm(excision: Procedure) -> None:
    backend = DeterministicBackend()
    counter = TokenCounter()
    cold, warm = _request(excision, False), _request(excision, True)
    u_cold = backend.account(cold, backend.plan(cold))
    u_warm = backend.account(warm, backend.plan(warm))
    system = {"role": "system", "content": system_prompt()}
    assert u_cold.cached_input_tokens == 0
    assert u_warm.cached_input_tokens == counter.count_message(system) > 0
    # Caching changes what is prefilled, not what is sent.
    assert (u_warm.input_tokens, u_warm.output_tokens) == (u_cold.input_tokens, u_cold.output_tokens)
    assert u_warm.uncached_total == u_warm.total - u_warm.cached_input_tokens


def test_token_usage_cached_is_a_subset_of_input() -> None:
    assert (TokenUsage(10, 5, 4) + TokenUsage(7, 1, 7)) == TokenUsage(17, 6, 11)
    with pytest.raises(ValueError):
        TokenUsage(10, 5, 11)
    with pytest.raises(ValueError):
        TokenUsage(10, 5, -1)


@pytest.mark.parametrize("factory", [RoboAssistAgent, full_replan_agent, ReactiveAgent])
def test_episode_reports_uncached_tokens_beside_the_paper_count(factory) -> None:  # type: ignore[no-untyped-def]
    for seed in range(3):
        spec = draw_episode(seed, CONFIG, WF)
        result = run_episode(factory(spec.procedure), seed, CONFIG, WF)
        calls = result.planning_calls
        assert calls[0].cached_input_tokens == 0  # the session's first call finds a cold cache
        assert all(c.cached_input_tokens > 0 for c in calls[1:])
        post = [c for c in calls if result.update_time is not None and c.time >= result.update_time]
        assert result.post_update_tokens == sum(c.tokens for c in post)
        assert result.post_update_uncached_tokens == sum(c.tokens - c.cached_input_tokens for c in post)
        assert result.post_update_uncached_tokens < result.post_update_tokens


def test_prompt_cache_latency_model_skips_prefill_of_cached_input() -> None:
    spec = draw_episode(0, CONFIG, WF)
    call = run_episode(RoboAssistAgent(spec.procedure), 0, CONFIG, WF).planning_calls[1]
    cached = replace(CONFIG, latency=replace(CONFIG.latency, prompt_cache=True))
    saved = CONFIG.planning_time(call) - cached.planning_time(call)
    assert saved == pytest.approx(call.cached_input_tokens / CONFIG.latency.prefill_tokens_per_s)


def test_paired_ratio() -> None:
    r = paired_ratio([1.0, 2.0, 3.0, 4.0], [2.0, 4.0, 6.0, 9.0])
    assert r.value == pytest.approx(10 / 21)
    assert r.low <= r.value <= r.high and r.n == 4
    assert paired_ratio([1.0, 2.0, 3.0, 4.0], [2.0, 4.0, 6.0, 9.0]) == r  # seeded: reproducible
    assert paired_ratio([1.0, 1.0], [2.0, 2.0]).low == pytest.approx(0.5)
    with pytest.raises(ValueError):
        paired_ratio([1.0], [1.0, 2.0])
    assert paired_ratio([], []).value != paired_ratio([], []).value  # NaN


def _requests_of_every_method(seeds: range, config: SymbolicEpisodeConfig) -> list[PlanRequest]:
    """Every planning request RoboAssist, FullReplan and the Reactive agent make in these episodes."""
    requests: list[PlanRequest] = []
    for seed in seeds:
        spec = draw_episode(seed, config, WF)
        for factory in (RoboAssistAgent, full_replan_agent, ReactiveAgent):
            spy = SpyBackend()
            run_episode(factory(spec.procedure, spy), seed, config, WF)  # type: ignore[operator]
            requests += spy.requests
    return requests


@pytest.mark.parametrize("scenario_name", ["request_order", "request_order_later", "multi_object"])
def test_the_prompt_state_holds_every_fact_the_planner_reads(scenario_name: str) -> None:
    """The prompt sends only the state facts relevant to the requested requirements; planning from
    the state rebuilt from the prompt alone gives the same plan as planning from the full state, so
    nothing the (suffix) planner reads is left out — for every method's requests."""
    from roboassist_vla.planner.backends.prompt import planning_state_from_json
    from roboassist_vla.planner.scenarios import SCENARIOS

    backend = DeterministicBackend()
    requests = _requests_of_every_method(range(6), SCENARIOS[scenario_name].config)
    assert len(requests) > 50
    pruned = 0
    for request in requests:
        state_json = context_json(request)["state"]
        assert isinstance(state_json, dict)
        rebuilt = planning_state_from_json(state_json)
        full, from_prompt = backend.plan(request), backend.plan(replace(request, start_state=rebuilt))
        assert (from_prompt.tasks, from_prompt.blocked) == (full.tasks, full.blocked)
        requested = {r.obj for r in request.requirements}
        assert set(state_json["objects"]) <= requested  # nothing about objects it does not plan for
        pruned += len(request.start_state.object_sites()) - len(state_json["objects"])
    assert pruned > 0
