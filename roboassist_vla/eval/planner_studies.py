"""The planner benchmark's studies beside the scenario cells: scaling, utterance reading, the ratio
floor and the agent's decision-cycle time, each as data and as a markdown section."""

from __future__ import annotations

import gc
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass

from roboassist_vla.eval.planner_scaling import ScalingCell
from roboassist_vla.eval.planner_utterances import SPLITS, UtteranceScore, load_items, score
from roboassist_vla.eval.statistics import Ratio, Summary, summarize
from roboassist_vla.planner.agent_step import RoboAssistAgent
from roboassist_vla.planner.backends.base import PlanRequest, PlanResult
from roboassist_vla.planner.backends.deterministic import DeterministicBackend
from roboassist_vla.planner.history import PlanningCall
from roboassist_vla.planner.human_track import HumanTrack
from roboassist_vla.planner.latency_model import LLMLatencyModel
from roboassist_vla.planner.skills import default_skill_library
from roboassist_vla.planner.symbolic_episode import SymbolicEpisodeConfig, draw_episode, run_episode
from roboassist_vla.planner.workflow_knowledge import default_workflow
from roboassist_vla.planner.world_state import WorldState


@dataclass(frozen=True)
class RatioFloor:
    """What a planning call that regenerates nothing still costs, and the lowest ratio it allows."""

    tokens: int
    latency_s: float
    #: FullReplan's mean update-cycle cost on the scenario (tokens, modeled seconds).
    full_tokens: float
    full_latency_s: float

    @property
    def token_floor(self) -> float:
        return self.tokens / self.full_tokens if self.full_tokens else math.nan

    @property
    def latency_floor(self) -> float:
        return self.latency_s / self.full_latency_s if self.full_latency_s else math.nan


def ratio_floor(
    world: WorldState, latency: LLMLatencyModel, full_tokens: float, full_latency_s: float
) -> RatioFloor:
    """The cost of an empty call (no requirement, no history) from ``world``, against FullReplan's."""
    backend = DeterministicBackend()
    request = PlanRequest(
        "residual", "request_update", world, (), (), HumanTrack(), (), default_skill_library()
    )
    usage = backend.account(request, PlanResult(()))
    call = PlanningCall(0.0, "residual", "floor", 0, 0, 0, usage.input_tokens, usage.output_tokens, 0.0)
    return RatioFloor(usage.total, latency.call_time(call), full_tokens, full_latency_s)


@dataclass
class _Timed:
    """Wraps an agent; records the wall time (ms) of each decision cycle."""

    agent: RoboAssistAgent
    times: list[float]

    @property
    def method(self) -> str:
        return self.agent.method

    def initial_state(self, world: WorldState, t: float = 0.0) -> object:
        return self.agent.initial_state(world, t)

    def step(self, state, obs):  # type: ignore[no-untyped-def]
        t0 = time.perf_counter()
        result = self.agent.step(state, obs)
        self.times.append(1e3 * (time.perf_counter() - t0))
        return result


def cycle_times(episode: SymbolicEpisodeConfig, seeds: Sequence[int]) -> Summary:
    """Wall time (ms) of every RoboAssist decision cycle over the episodes (deterministic backend, GC off)."""
    workflow = default_workflow()
    times: list[float] = []
    for seed in seeds:
        spec = draw_episode(seed, episode, workflow)
        gc.collect()
        gc.disable()
        try:
            run_episode(_Timed(RoboAssistAgent(spec.procedure), times), seed, episode, workflow)  # type: ignore[arg-type]
        finally:
            gc.enable()
    return summarize(times)


def utterance_scores() -> list[UtteranceScore]:
    items = load_items()
    return [score(items, split) for split in (*SPLITS, "all")]


def _r(r: Ratio) -> str:
    return "N/A" if math.isnan(r.value) else f"{r.value:.2f}× [{r.low:.2f}, {r.high:.2f}]"


def scaling_markdown(cells: Sequence[ScalingCell]) -> list[str]:
    if not cells:
        return []
    n = cells[0].samples
    lines = [
        "## Scaling: one two-delivery swap, queue length × k* position",
        "",
        f"{n} seeded update cycles per cell (synthetic procedures of object instances, whole queue "
        "planned, the robot executing the first task), RoboAssist and FullReplan on identical inputs. "
        "Cost per update: planning tokens (input + output, cached or not) and the latency model's time; "
        "ratios paired by seed.",
        "",
        "| queue (tasks) | k* | RoboAssist tokens | FullReplan tokens | RoboAssist latency s "
        "| FullReplan latency s | re-planned R / F | token ratio | latency ratio |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for c in cells:
        res, full = c.cost["residual"], c.cost["full"]
        lines.append(
            f"| {c.queue_length} ({c.queue_tasks.mean:.0f}) | {c.position} | {res['tokens'].mean:.0f} "
            f"| {full['tokens'].mean:.0f} | {res['latency_s'].mean:.2f} | {full['latency_s'].mean:.2f} "
            f"| {res['re-planned tasks'].mean:.1f} / {full['re-planned tasks'].mean:.1f} "
            f"| {_r(c.ratios['tokens'])} | {_r(c.ratios['latency_s'])} |"
        )
    return [*lines, ""]


def utterance_markdown(scores: Sequence[UtteranceScore]) -> list[str]:
    if not scores:
        return []
    lines = [
        "## Utterance reading (deterministic reader, hand-written set)",
        "",
        "`planner/workflows/utterances_heldout.yaml`, split by a CRC-32 of the text; the reader's rules were "
        "written looking at the dev half only. Correct = the reading of every node of the procedure matches.",
        "",
        "| split | correct [95% Wilson] | false confirmations | of them from negations/questions/hedges |",
        "|---|---|---|---|",
    ]
    for s in scores:
        lines.append(
            f"| {s.split} | {s.correct} | {s.false_confirmations} | {s.false_confirmations_negative} |"
        )
    errors = [e for s in scores if s.split == "all" for e in s.errors]
    if errors:
        lines += ["", "Misread: " + "; ".join(f"“{t}” expected {e} got {g}" for t, e, g in errors)]
    return [*lines, ""]


def floor_markdown(floor: RatioFloor | None, cycle_ms: Summary | None) -> list[str]:
    lines: list[str] = []
    if floor is not None:
        lines += [
            "## Ratio floor",
            "",
            f"A planning call that regenerates nothing (static instructions, the skill and state "
            f"skeleton, an empty reply) still costs {floor.tokens} tokens and {floor.latency_s:.2f} s under "
            f"the latency model. Against FullReplan's mean update cycle on the paper-like trial "
            f"({floor.full_tokens:.0f} tokens, {floor.full_latency_s:.2f} s), no method can go below "
            f"{floor.token_floor:.2f}× tokens or {floor.latency_floor:.2f}× latency on one update call.",
            "",
        ]
    if cycle_ms is not None and cycle_ms.n:
        lines += [
            "## Agent decision cycle (deterministic backend)",
            "",
            f"RoboAssist `step` wall time over {cycle_ms.n} decision cycles: mean {cycle_ms.mean:.3f} ms, "
            f"p95 {cycle_ms.p95:.3f} ms (GC paused; the machine may be shared, which only lengthens it).",
            "",
        ]
    return lines
