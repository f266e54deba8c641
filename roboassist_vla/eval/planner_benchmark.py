"""The planner benchmark: RoboAssist (residual) vs FullReplan vs Reactive vs Scripted FSM.

Every method runs the same seeded symbolic episodes of a scenario
(:mod:`roboassist_vla.planner.scenarios`) with the same planner backend, skills, memory, retry
limit and task budget. Reported per method: success with 95 % Wilson intervals; replanning latency
for the request update — measured planner wall time (ms) and the time the runtime waits under the
explicit latency model (:mod:`roboassist_vla.planner.latency_model`); post-update tokens (the
paper's count: every planning input and output token from the update to the end of the trial) and
the uncached part beside it; re-planned tasks; planning tokens over the whole trial. Ratios
RoboAssist / FullReplan and RoboAssist / Reactive are paired by seed, each with a 95 % percentile
bootstrap interval (ratio of means over the seeds where both methods accepted the update).

The update cycle is also re-run by RoboAssist and FullReplan on identical inputs
(:func:`same_state`): its compute time, and its tokens split by where k* falls (at the first
pending task both regenerate the same tasks from the same request; after it, residual keeps the
prefix), with the prompt broken down per context component and where k* lands in the queue
(:data:`PLACEMENT`). Every planning method reads the same anticipation horizon
(``AgentConfig.anticipation_stages``; ``None`` ⇒ the whole procedure, the default).
"""

from __future__ import annotations

import gc
import statistics
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field

from roboassist_vla.eval.statistics import Ratio, Summary, paired_ratio, summarize, wilson_interval
from roboassist_vla.planner.agent_state import AgentConfig
from roboassist_vla.planner.agent_step import RoboAssistAgent
from roboassist_vla.planner.backends.base import PlanRequest, PlanResult
from roboassist_vla.planner.backends.config import BackendConfig, make_backend
from roboassist_vla.planner.backends.deterministic import DeterministicBackend
from roboassist_vla.planner.backends.error_model import PlannerErrorModel
from roboassist_vla.planner.backends.prompt import compact_json, context_json, plan_json, system_prompt
from roboassist_vla.planner.baselines.full_replan import full_replan_agent
from roboassist_vla.planner.baselines.reactive_agent import ReactiveAgent
from roboassist_vla.planner.baselines.scripted_fsm import ScriptedFSM
from roboassist_vla.planner.history import PlanningCall
from roboassist_vla.planner.observations import Observations
from roboassist_vla.planner.robot_task import RobotTask, TaskRole
from roboassist_vla.planner.symbolic_episode import (
    EpisodeResult,
    Method,
    SymbolicEpisodeConfig,
    draw_episode,
    run_episode,
)
from roboassist_vla.planner.workflow_knowledge import Procedure, WorkflowKnowledge, default_workflow

RESIDUAL, FULL, REACTIVE, FSM = "RoboAssist (residual)", "FullReplan", "Reactive agent", "Scripted FSM"
METHODS = (RESIDUAL, FULL, REACTIVE, FSM)
#: Methods that plan with the backend (the FSM follows its script: no planning calls).
PLANNING_METHODS = (RESIDUAL, FULL, REACTIVE)


@dataclass(frozen=True)
class BenchmarkSetup:
    """What every method shares in one benchmark cell."""

    scenario: str
    episode: SymbolicEpisodeConfig
    agent: AgentConfig = field(default_factory=AgentConfig)
    backend: BackendConfig = field(default_factory=BackendConfig)
    errors: PlannerErrorModel = field(default_factory=PlannerErrorModel)


def make_method(name: str, procedure: Procedure, setup: BenchmarkSetup) -> Method:
    """Method ``name`` over ``procedure`` with the shared backend and agent options."""
    if name == FSM:
        return ScriptedFSM(procedure, config=setup.agent)
    backend = make_backend(setup.backend, setup.errors)
    if name == RESIDUAL:
        return RoboAssistAgent(procedure, backend, setup.agent)
    if name == FULL:
        return full_replan_agent(procedure, backend, setup.agent)
    if name == REACTIVE:
        return ReactiveAgent(procedure, backend, setup.agent)
    raise ValueError(f"method {name!r} must be one of {list(METHODS)}")


def run_one(name: str, seed: int, setup: BenchmarkSetup, workflow: WorkflowKnowledge) -> EpisodeResult:
    """Method ``name`` on the symbolic episode of ``seed`` (the same draw for every method)."""
    spec = draw_episode(seed, setup.episode, workflow)
    method = make_method(name, spec.procedure, setup)
    # Collect between episodes, not inside them: a GC pause inside a timed planning call would
    # be charged to whichever method happened to trigger it.
    gc.collect()
    gc.disable()
    try:
        return run_episode(method, seed, setup.episode, workflow)
    finally:
        gc.enable()


def _run_chunk(args: tuple[str, list[int], BenchmarkSetup]) -> list[EpisodeResult]:
    name, seeds, setup = args
    workflow = default_workflow()
    return [run_one(name, seed, setup, workflow) for seed in seeds]


def run_methods(
    setup: BenchmarkSetup,
    seeds: list[int],
    workers: int,
    progress: Callable[[str], None] | None = None,
    methods: tuple[str, ...] = METHODS,
) -> dict[str, list[EpisodeResult]]:
    """Each of ``methods`` on every seed (sorted by seed); ``workers`` > 1 splits the seeds over
    processes. ``progress(method)`` is called after each method finished."""
    results: dict[str, list[EpisodeResult]] = {}
    chunks = [seeds[i::workers] for i in range(workers)]
    pool = ProcessPoolExecutor(workers) if workers > 1 else None
    try:
        for name in methods:
            jobs = [(name, c, setup) for c in chunks]
            parts = pool.map(_run_chunk, jobs) if pool else map(_run_chunk, jobs)
            results[name] = sorted((r for part in parts for r in part), key=lambda r: r.seed)
            if progress:
                progress(name)
    finally:
        if pool:
            pool.shutdown()
    return results


def accepted_update(r: EpisodeResult) -> bool:
    """The trial had a request update that the method accepted and replanned for."""
    return r.update_time is not None and r.update_latency_model_s is not None and r.post_update_calls > 0


def _post_update(r: EpisodeResult, metric: Callable[[PlanningCall], float]) -> float:
    return float(
        sum(metric(c) for c in r.planning_calls if r.update_time is not None and c.time >= r.update_time)
    )


def _planning_tokens(r: EpisodeResult) -> float:
    return float(sum(c.tokens for c in r.planning_calls))


#: Per-episode metrics of a trial with an accepted update: name → (value, unit).
UPDATE_METRICS: dict[str, Callable[[EpisodeResult], float]] = {
    "latency_s": lambda r: r.update_latency_model_s,  # type: ignore[dict-item,return-value]
    "latency_compute_ms": lambda r: 1e3 * r.update_latency_s,  # type: ignore[operator]
    "post_update_tokens": lambda r: float(r.post_update_tokens),
    "post_update_uncached_tokens": lambda r: float(r.post_update_uncached_tokens),
    "post_update_input_tokens": lambda r: _post_update(r, lambda c: c.input_tokens),
    "post_update_output_tokens": lambda r: _post_update(r, lambda c: c.output_tokens),
    "post_update_replanned_tasks": lambda r: float(r.post_update_regenerated),
    "post_update_attempts": lambda r: _post_update(r, lambda c: c.attempts),
}


@dataclass(frozen=True)
class MethodReport:
    method: str
    success: str
    success_rate: float
    ci_low: float
    ci_high: float
    n: int
    n_updated: int
    update: dict[str, Summary]
    planning_tokens: Summary
    planning_call_p95_ms: float
    aborted: int
    failures: dict[str, int]


def method_report(name: str, results: list[EpisodeResult]) -> MethodReport:
    ok = sum(r.success for r in results)
    prop = wilson_interval(ok, len(results))
    updated = [r for r in results if accepted_update(r)]
    failures: dict[str, int] = {}
    for r in results:
        if not r.success:
            key = r.failure.split(":")[0].split("(")[0].split(";")[0].strip()
            failures[key] = failures.get(key, 0) + 1
    calls = [c.latency_s * 1e3 for r in results for c in r.planning_calls]
    return MethodReport(
        name,
        str(prop),
        prop.rate,
        prop.low,
        prop.high,
        len(results),
        len(updated),
        {k: summarize([f(r) for r in updated]) for k, f in UPDATE_METRICS.items()},
        summarize([_planning_tokens(r) for r in results]),
        summarize(calls).p95 if calls else float("nan"),
        sum("agent aborted" in r.failure for r in results),
        dict(sorted(failures.items(), key=lambda kv: -kv[1])),
    )


def paired_ratios(num: list[EpisodeResult], den: list[EpisodeResult]) -> dict[str, Ratio]:
    """num / den per metric, paired by seed, with 95 % bootstrap intervals.

    Update metrics use the seeds where both methods accepted the update; ``planning_tokens`` (the
    whole trial, also defined without an update) uses every seed.
    """
    by_seed = {r.seed: r for r in den}
    pairs = [(a, by_seed[a.seed]) for a in num if a.seed in by_seed]
    both = [(a, b) for a, b in pairs if accepted_update(a) and accepted_update(b)]
    out = {
        k: paired_ratio([f(a) for a, _ in both], [f(b) for _, b in both]) for k, f in UPDATE_METRICS.items()
    }
    out["planning_tokens"] = paired_ratio(
        [_planning_tokens(a) for a, _ in pairs], [_planning_tokens(b) for _, b in pairs]
    )
    return out


# --- the update cycle on identical inputs -------------------------------------------------------


@dataclass
class _CaptureUpdateStep:
    """Wraps an agent; keeps the (state, observations) of the cycle that commits the update's replan."""

    agent: RoboAssistAgent
    seen_update: bool = False
    captured: tuple[object, Observations] | None = None

    @property
    def method(self) -> str:
        return self.agent.method

    def initial_state(self, world, time: float = 0.0):  # type: ignore[no-untyped-def]
        return self.agent.initial_state(world, time)

    def step(self, state, obs: Observations):  # type: ignore[no-untyped-def]
        self.seen_update |= bool(obs.updates)
        result = self.agent.step(state, obs)
        if self.seen_update and result.planning and self.captured is None:
            self.captured = (state, obs)
        return result


def _time_step(agent: RoboAssistAgent, state: object, obs: Observations, repeats: int) -> float:
    """Median wall time (s) of one decision cycle on a fixed input, GC paused."""
    times = []
    gc.disable()
    try:
        for _ in range(repeats):
            t0 = time.perf_counter()
            agent.step(state, obs)  # type: ignore[arg-type]
            times.append(time.perf_counter() - t0)
    finally:
        gc.enable()
    return statistics.median(times)


class _Recording(DeterministicBackend):
    """The deterministic backend, adding each call's prompt tokens per context component to a tally."""

    def __init__(self, tally: dict[str, int]) -> None:
        super().__init__()
        self.tally = tally

    def plan(self, request: PlanRequest) -> PlanResult:
        result = super().plan(request)
        count = self.counter.count
        self.tally["system prompt (K)"] = self.tally.get("system prompt (K)", 0) + count(system_prompt())
        for key, value in context_json(request).items():
            self.tally[key] = self.tally.get(key, 0) + count(compact_json(value))
        self.tally["reply"] = self.tally.get("reply", 0) + count(plan_json(result.tasks, result.blocked))
        return result


CallPair = tuple[tuple[PlanningCall, ...], tuple[PlanningCall, ...]]


@dataclass(frozen=True)
class SameState:
    """The update-replanning cycle re-run by RoboAssist and FullReplan on identical inputs."""

    compute_ms: dict[str, Summary]
    #: Per group ("k* after the first pending task", "k* at the first pending task", "all update
    #: cycles"): metric → RoboAssist / FullReplan ratio of sums with a 95 % bootstrap interval.
    groups: dict[str, dict[str, Ratio]]
    #: Summed prompt tokens per context component (and the reply), residual and FullReplan.
    components: dict[str, dict[str, int]]
    #: Where k* lands, per update cycle (tasks, mean/p95 over the cycles): see :data:`PLACEMENT`.
    placement: dict[str, Summary] = field(default_factory=dict)


#: Per-cycle placement of k*, from the calls (residual, FullReplan) and FullReplan's committed queue.
_Placement = Callable[[tuple[PlanningCall, ...], tuple[PlanningCall, ...], tuple[RobotTask, ...]], float]
PLACEMENT: dict[str, _Placement] = {
    "unfinished tasks in the committed queue": lambda r, f, q: sum(t.status.unfinished for t in q),
    "unfinished deliveries in the committed queue": lambda r, f, q: sum(
        t.status.unfinished and t.role is TaskRole.DELIVER for t in q
    ),
    # FullReplan keeps only the unfinished tasks before the first pending one (the executing task), so
    # the difference is the pending tasks that lie ahead of k*.
    "pending tasks ahead of k* (kept by RoboAssist)": lambda r, f, q: (
        sum(c.retained for c in r) - sum(c.retained for c in f)
    ),
    "tasks regenerated, RoboAssist": lambda r, f, q: sum(c.regenerated for c in r),
    "tasks regenerated, FullReplan": lambda r, f, q: sum(c.regenerated for c in f),
}


def same_state(seeds: list[int], setup: BenchmarkSetup) -> SameState:
    """The cycle in which RoboAssist commits the replan for the request update, re-run by RoboAssist
    and by FullReplan (same state, same observations): compute time and the calls each makes."""
    workflow = default_workflow()
    times: dict[str, list[float]] = {"residual": [], "full": []}
    calls: list[CallPair] = []
    queues: list[tuple[RobotTask, ...]] = []
    components: dict[str, dict[str, int]] = {"residual": {}, "full": {}}
    for seed in seeds:
        spec = draw_episode(seed, setup.episode, workflow)
        capture = _CaptureUpdateStep(make_method(RESIDUAL, spec.procedure, setup))  # type: ignore[arg-type]
        run_episode(capture, seed, setup.episode, workflow)  # type: ignore[arg-type]
        if capture.captured is None:
            continue
        state, obs = capture.captured
        full = make_method(FULL, spec.procedure, setup)
        times["residual"].append(_time_step(capture.agent, state, obs, 15))
        times["full"].append(_time_step(full, state, obs, 15))  # type: ignore[arg-type]
        res_call = capture.agent.step(state, obs).planning  # type: ignore[arg-type]
        full_step = full.step(state, obs)  # type: ignore[arg-type]
        calls.append((res_call, full_step.planning))
        queues.append(full_step.state.tasks)
        RoboAssistAgent(spec.procedure, _Recording(components["residual"]), setup.agent).step(state, obs)  # type: ignore[arg-type]
        full_replan_agent(spec.procedure, _Recording(components["full"]), setup.agent).step(state, obs)  # type: ignore[arg-type]
    groups: dict[str, list[CallPair]] = {
        "k* after the first pending task": [],
        "k* at the first pending task": [],
    }
    for res, full in calls:
        # Where regeneration started (k, recorded also for a call that failed): later ⇔ residual kept
        # pending tasks that FullReplan regenerated.
        later = max((c.k_star or 0 for c in res), default=0) > max((c.k_star or 0 for c in full), default=0)
        groups["k* after the first pending task" if later else "k* at the first pending task"].append(
            (res, full)
        )
    groups["all update cycles"] = calls
    metrics: dict[str, Callable[[PlanningCall], float]] = {
        "tokens": lambda c: c.tokens,
        "uncached": lambda c: c.uncached_tokens,
        "input": lambda c: c.input_tokens,
        "output": lambda c: c.output_tokens,
        "re-planned tasks": lambda c: c.regenerated,
        "latency": setup.episode.planning_time,
    }

    def ratio(pairs: list[CallPair], f: Callable[[PlanningCall], float]) -> Ratio:
        return paired_ratio(
            [sum(f(c) for c in r) for r, _ in pairs], [sum(f(c) for c in b) for _, b in pairs]
        )

    return SameState(
        {k: summarize([v * 1e3 for v in vs]) for k, vs in times.items()},
        {g: {m: ratio(pairs, f) for m, f in metrics.items()} for g, pairs in groups.items()},
        components,
        {
            k: summarize([f(r, b, q) for (r, b), q in zip(calls, queues, strict=True)])
            for k, f in PLACEMENT.items()
        },
    )


@dataclass(frozen=True)
class ScenarioResult:
    """One benchmark cell: a scenario under one backend / error-model setting."""

    scenario: str
    description: str
    setup: BenchmarkSetup
    episodes: int
    wall_s: float
    reports: dict[str, MethodReport]
    #: "RoboAssist / FullReplan" and "RoboAssist / Reactive agent": metric → paired ratio.
    ratios: dict[str, dict[str, Ratio]]
    same_state: SameState | None


def run_scenario(
    setup: BenchmarkSetup,
    description: str,
    seeds: list[int],
    workers: int,
    same_state_samples: int,
    progress: Callable[[str], None] | None = None,
) -> ScenarioResult:
    t0 = time.perf_counter()
    results = run_methods(setup, seeds, workers, progress)
    wall = time.perf_counter() - t0
    reports = {name: method_report(name, rs) for name, rs in results.items()}
    ratios = {
        f"{RESIDUAL} / {FULL}": paired_ratios(results[RESIDUAL], results[FULL]),
        f"{RESIDUAL} / {REACTIVE}": paired_ratios(results[RESIDUAL], results[REACTIVE]),
    }
    same = None
    if setup.episode.order_update and same_state_samples > 0:
        same = same_state(seeds[:same_state_samples], setup)
    return ScenarioResult(setup.scenario, description, setup, len(seeds), wall, reports, ratios, same)
