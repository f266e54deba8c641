"""Planner benchmark: RoboAssist (residual) vs FullReplan vs Reactive vs Scripted FSM.

Run: ``.venv/bin/python bench/planner.py [--episodes 1000] [--workers 2] [--json out.json]``.

Every method runs the same seeded symbolic episodes (request-order adaptation: one order update
per trial, noisy evidence, skill failures, scene changes; see
``roboassist_vla/planner/symbolic_episode.py``) with the deterministic planner backend, whose token
counts are what an LLM would have been sent and would have replied (real o200k BPE). Reported per
method: success with 95 % Wilson intervals; replanning latency for the request update — measured
planner wall time (ms) and the modeled end-to-end time with an LLM (s; includes any interrupt
wait); post-update tokens (the paper's count: every input and output token) and, beside it, the
uncached count (minus the static system prompt a prefix-caching server serves from its cache
after a session's first call); re-planned tasks; and the ratios RoboAssist / FullReplan, as means
and paired by seed with 95 % bootstrap intervals. The update cycle is also re-run by both methods
on identical inputs and split by where k* falls: at the first pending task both regenerate the
same tasks from the same request (ratio 1 by construction); after it, residual replanning keeps the
prefix. ``--prompt-cache`` switches the latency model to a prefix-caching server. Goal (issue 6):
latency ≤ 0.25× and tokens ≤ 0.40× FullReplan's (the paper: 0.33× and 0.57×).
"""

from __future__ import annotations

import argparse
import gc
import json
import platform
import statistics
import sys
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass

from roboassist_vla.eval.statistics import Ratio, Summary, paired_ratio, summarize, wilson_interval
from roboassist_vla.planner.agent_state import AgentConfig
from roboassist_vla.planner.agent_step import RoboAssistAgent
from roboassist_vla.planner.backends.base import PlanRequest, PlanResult
from roboassist_vla.planner.backends.deterministic import DeterministicBackend
from roboassist_vla.planner.backends.prompt import compact_json, context_json, plan_json, system_prompt
from roboassist_vla.planner.baselines.full_replan import full_replan_agent
from roboassist_vla.planner.baselines.reactive_agent import ReactiveAgent
from roboassist_vla.planner.baselines.scripted_fsm import ScriptedFSM
from roboassist_vla.planner.history import PlanningCall
from roboassist_vla.planner.observations import Observations
from roboassist_vla.planner.symbolic_episode import (
    EpisodeResult,
    SymbolicEpisodeConfig,
    draw_episode,
    run_episode,
)
from roboassist_vla.planner.workflow_knowledge import default_workflow

METHODS: dict[str, Callable[..., object]] = {
    "RoboAssist (residual)": RoboAssistAgent,
    "FullReplan": full_replan_agent,
    "Reactive agent": ReactiveAgent,
    "Scripted FSM": ScriptedFSM,
}


def _run_chunk(args: tuple[str, list[int], SymbolicEpisodeConfig, AgentConfig]) -> list[EpisodeResult]:
    name, seeds, config, agent_config = args
    workflow = default_workflow()
    out = []
    for seed in seeds:
        spec = draw_episode(seed, config, workflow)
        method = METHODS[name](spec.procedure, config=agent_config)  # type: ignore[call-arg]
        # Collect between episodes, not inside them: a GC pause inside a timed planning call would
        # be charged to whichever method happened to trigger it.
        gc.collect()
        gc.disable()
        try:
            out.append(run_episode(method, seed, config, workflow))  # type: ignore[arg-type]
        finally:
            gc.enable()
    return out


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


@dataclass(frozen=True)
class SameState:
    """The update-replanning cycle re-run by RoboAssist and FullReplan on identical inputs."""

    compute_ms: dict[str, Summary]
    #: Per captured cycle: (residual calls, FullReplan calls) of that one step.
    calls: list[tuple[tuple[PlanningCall, ...], tuple[PlanningCall, ...]]]
    #: Summed prompt tokens per context component (and the reply), residual and FullReplan.
    components: dict[str, dict[str, int]]


class _Recording(DeterministicBackend):
    """The deterministic backend, adding each call's prompt tokens per context component to a tally."""

    def __init__(self, tally: dict[str, int]) -> None:
        super().__init__()
        self.tally = tally

    def plan(self, request: PlanRequest) -> PlanResult:
        result = super().plan(request)
        count = self.counter.count
        self.tally["system prompt (K)"] = self.tally.get("system prompt (K)", 0) + count(
            system_prompt(request.skills)
        )
        for key, value in context_json(request).items():
            self.tally[key] = self.tally.get(key, 0) + count(compact_json(value))
        self.tally["reply"] = self.tally.get("reply", 0) + count(plan_json(result.tasks, result.blocked))
        return result


def same_state_latency(
    seeds: list[int], config: SymbolicEpisodeConfig, agent_config: AgentConfig
) -> SameState:
    """Replanning on identical inputs: the cycle in which RoboAssist commits the replan for the
    request update, re-run by RoboAssist and by FullReplan (same state, same observations) — its
    compute time and the planning calls (tokens) each method makes in it."""
    workflow = default_workflow()
    out: dict[str, list[float]] = {"residual": [], "full": []}
    calls = []
    components: dict[str, dict[str, int]] = {"residual": {}, "full": {}}
    for seed in seeds:
        spec = draw_episode(seed, config, workflow)
        capture = _CaptureUpdateStep(RoboAssistAgent(spec.procedure, config=agent_config))
        run_episode(capture, seed, config, workflow)  # type: ignore[arg-type]
        if capture.captured is None:
            continue
        state, obs = capture.captured
        full = full_replan_agent(spec.procedure, config=agent_config)
        out["residual"].append(_time_step(capture.agent, state, obs, 15))
        out["full"].append(_time_step(full, state, obs, 15))
        res_rec = RoboAssistAgent(spec.procedure, _Recording(components["residual"]), agent_config)
        full_rec = full_replan_agent(spec.procedure, _Recording(components["full"]), agent_config)
        calls.append((res_rec.step(state, obs).planning, full_rec.step(state, obs).planning))  # type: ignore[arg-type]
    return SameState({k: summarize([v * 1e3 for v in vs]) for k, vs in out.items()}, calls, components)


def same_state_lines(same: SameState, config: SymbolicEpisodeConfig) -> list[str]:
    """Token and modeled-LLM-time ratios of the update cycle on identical inputs, split by whether
    k* lies after the first pending task (residual retains pending tasks) or at it (both methods then
    regenerate the same tasks from the same request)."""
    groups: dict[str, list[tuple[tuple[PlanningCall, ...], tuple[PlanningCall, ...]]]] = {
        "k* after the first pending task": [],
        "k* at the first pending task": [],
    }
    for res, full in same.calls:
        later = sum(c.retained for c in res) > sum(c.retained for c in full)
        groups["k* after the first pending task" if later else "k* at the first pending task"].append(
            (res, full)
        )
    groups["all update cycles"] = same.calls
    res_c, full_c = same.components["residual"], same.components["full"]
    lines = [
        "  prompt tokens by component, residual/FullReplan (sums over these cycles): "
        + ", ".join(f"{k} {res_c.get(k, 0)}/{full_c.get(k, 0)}" for k in full_c)
    ]
    for name, pairs in groups.items():

        def ratio(metric: Callable[[PlanningCall], float], pairs=pairs) -> Ratio:  # type: ignore[no-untyped-def]
            return paired_ratio(
                [sum(metric(c) for c in r) for r, _ in pairs], [sum(metric(c) for c in f) for _, f in pairs]
            )

        lines.append(
            f"  {name:<32} n={len(pairs):<4} tokens {ratio(lambda c: c.tokens)}, "
            f"uncached {ratio(lambda c: c.uncached_tokens)}, input {ratio(lambda c: c.input_tokens)}, "
            f"output {ratio(lambda c: c.output_tokens)}, re-planned tasks {ratio(lambda c: c.regenerated)}, "
            f"LLM time {ratio(config.planning_time)}"
        )
    return lines


@dataclass(frozen=True)
class MethodReport:
    method: str
    success: str
    success_rate: float
    ci_low: float
    ci_high: float
    latency_ms: Summary
    latency_model_s: Summary
    post_update_tokens: Summary
    post_update_regenerated: Summary
    post_update_output_tokens: Summary
    post_update_input_tokens: Summary
    post_update_uncached_tokens: Summary
    planning_call_p95_ms: float
    failures: dict[str, int]


def report(name: str, results: list[EpisodeResult]) -> MethodReport:
    ok = sum(r.success for r in results)
    prop = wilson_interval(ok, len(results))
    updated = [r for r in results if r.update_time is not None and r.update_latency_s is not None]
    failures: dict[str, int] = {}
    for r in results:
        if not r.success:
            key = r.failure.split(":")[0].split("(")[0].strip()
            failures[key] = failures.get(key, 0) + 1
    calls = [c.latency_s * 1e3 for r in results for c in r.planning_calls]
    return MethodReport(
        name,
        str(prop),
        prop.rate,
        prop.low,
        prop.high,
        summarize([r.update_latency_s * 1e3 for r in updated]),  # type: ignore[operator]
        summarize([r.update_latency_model_s for r in updated if r.update_latency_model_s is not None]),
        summarize(
            [
                float(r.post_update_tokens)
                for r in results
                if r.update_time is not None and r.post_update_calls
            ]
        ),
        summarize(
            [
                float(r.post_update_regenerated)
                for r in results
                if r.update_time is not None and r.post_update_calls
            ]
        ),
        summarize(
            [
                float(sum(c.output_tokens for c in r.planning_calls if c.time >= r.update_time))
                for r in results
                if r.update_time is not None and r.post_update_calls
            ]
        ),
        summarize(
            [
                float(sum(c.input_tokens for c in r.planning_calls if c.time >= r.update_time))
                for r in results
                if r.update_time is not None and r.post_update_calls
            ]
        ),
        summarize(
            [
                float(r.post_update_uncached_tokens)
                for r in results
                if r.update_time is not None and r.post_update_calls
            ]
        ),
        summarize(calls).p95 if calls else float("nan"),
        dict(sorted(failures.items(), key=lambda kv: -kv[1])),
    )


def paired_ratios(res: list[EpisodeResult], full: list[EpisodeResult]) -> dict[str, Ratio]:
    """RoboAssist / FullReplan over the seeds where both accepted the update (same episodes)."""
    by_seed = {r.seed: r for r in full}
    pairs = [(r, by_seed[r.seed]) for r in res if r.seed in by_seed]
    lat = [
        (a, b)
        for a, b in pairs
        if a.update_latency_model_s is not None and b.update_latency_model_s is not None
    ]
    tok = [(a, b) for a, b in pairs if a.post_update_calls and b.post_update_calls]
    return {
        "latency_llm_model": paired_ratio(
            [a.update_latency_model_s for a, _ in lat],  # type: ignore[misc]
            [b.update_latency_model_s for _, b in lat],  # type: ignore[misc]
        ),
        "post_update_tokens": paired_ratio(
            [a.post_update_tokens for a, _ in tok], [b.post_update_tokens for _, b in tok]
        ),
        "post_update_uncached_tokens": paired_ratio(
            [a.post_update_uncached_tokens for a, _ in tok], [b.post_update_uncached_tokens for _, b in tok]
        ),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--episodes", type=int, default=1000)
    parser.add_argument("--seed0", type=int, default=0)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--procedure", default="", help="one procedure id (default: drawn per seed)")
    parser.add_argument("--json", default="", help="also write the numbers to this file")
    parser.add_argument("--latency-samples", type=int, default=300, help="episodes for the same-state timing")
    parser.add_argument(
        "--lookahead", type=int, default=AgentConfig.lookahead_stages, help="stages anticipated"
    )
    parser.add_argument(
        "--prompt-cache",
        action="store_true",
        help="latency model of a prefix-caching server: cached input (the system prompt) costs no prefill",
    )
    args = parser.parse_args(argv)
    config = SymbolicEpisodeConfig(procedure_id=args.procedure, prompt_cache=args.prompt_cache)
    seeds = list(range(args.seed0, args.seed0 + args.episodes))
    chunks = [seeds[i :: args.workers] for i in range(args.workers)]
    t0 = time.perf_counter()
    results: dict[str, list[EpisodeResult]] = {}
    with ProcessPoolExecutor(args.workers) as pool:
        for name in METHODS:
            agent_config = AgentConfig(lookahead_stages=args.lookahead)
            parts = pool.map(_run_chunk, [(name, c, config, agent_config) for c in chunks])
            results[name] = sorted((r for part in parts for r in part), key=lambda r: r.seed)
    wall = time.perf_counter() - t0
    reports = [report(name, rs) for name, rs in results.items()]
    n_upd = sum(r.update_time is not None for r in results["RoboAssist (residual)"])
    print(
        f"planner benchmark: {args.episodes} seeded symbolic episodes x {len(METHODS)} methods "
        f"({n_upd} with a request-order update), {wall:.1f} s on {args.workers} worker(s), "
        f"Python {platform.python_version()}, deterministic backend, o200k_base token counts"
    )
    print(
        f"task budget: sum of stage max durations + {config.budget_per_need_s:.0f} s per need; "
        "LLM latency model "
        f"per call: {config.planner_overhead_s} s + input/{config.prefill_tokens_per_s:.0f} + "
        f"output/{config.decode_tokens_per_s:.0f} tok/s"
        + (" (cached input: no prefill)" if config.prompt_cache else " (every input token prefilled)")
    )
    header = (
        f"{'method':<22} {'success [95% Wilson]':<30} {'lat ms mean/p95':>16} {'lat LLM s mean/p95':>19} "
        f"{'post-upd tokens mean/p95':>25} {'uncached':>9} {'re-planned tasks':>16}"
    )
    print(header)
    print("-" * len(header))
    for rep in reports:
        lat, mod, tok, reg = (
            rep.latency_ms,
            rep.latency_model_s,
            rep.post_update_tokens,
            rep.post_update_regenerated,
        )
        na = rep.method == "Scripted FSM"
        print(
            f"{rep.method:<22} {rep.success:<30} "
            + (
                f"{'N/A':>16} {'N/A':>19} {'N/A':>25} {'N/A':>9} {'N/A':>16}"
                if na
                else f"{lat.mean:>7.3f}/{lat.p95:<8.3f} {mod.mean:>8.2f}/{mod.p95:<10.2f} "
                f"{tok.mean:>11.0f}/{tok.p95:<13.0f} {rep.post_update_uncached_tokens.mean:>9.0f} "
                f"{reg.mean:>16.1f}"
            )
        )
    by = {r.method: r for r in reports}
    res, full, rea = by["RoboAssist (residual)"], by["FullReplan"], by["Reactive agent"]
    ratios = {
        "latency_measured": res.latency_ms.mean / full.latency_ms.mean,
        "latency_llm_model": res.latency_model_s.mean / full.latency_model_s.mean,
        "post_update_tokens": res.post_update_tokens.mean / full.post_update_tokens.mean,
        "post_update_uncached_tokens": res.post_update_uncached_tokens.mean
        / full.post_update_uncached_tokens.mean,
        "post_update_input_tokens": res.post_update_input_tokens.mean / full.post_update_input_tokens.mean,
        "post_update_output_tokens": res.post_update_output_tokens.mean / full.post_update_output_tokens.mean,
        "post_update_replanned_tasks": res.post_update_regenerated.mean / full.post_update_regenerated.mean,
    }
    print()
    print(
        "ratios RoboAssist / FullReplan (mean):  "
        + ", ".join(f"{k} {v:.2f}x" for k, v in ratios.items())
        + "   [goal: latency <= 0.25x, tokens <= 0.40x; paper 0.33x, 0.57x]"
    )
    paired = paired_ratios(results["RoboAssist (residual)"], results["FullReplan"])
    print("paired by seed, 95% bootstrap:          " + ", ".join(f"{k} {v}" for k, v in paired.items()))
    print(
        "ratios RoboAssist / Reactive (mean):    "
        f"latency_llm_model {res.latency_model_s.mean / rea.latency_model_s.mean:.2f}x, "
        f"post_update_tokens {res.post_update_tokens.mean / rea.post_update_tokens.mean:.2f}x"
    )
    print(
        f"deterministic planning call p95 (all calls): RoboAssist {res.planning_call_p95_ms:.2f} ms, "
        f"FullReplan {full.planning_call_p95_ms:.2f} ms, Reactive {rea.planning_call_p95_ms:.2f} ms"
        "  [target <= 5 ms]"
    )
    same = same_state_latency(
        seeds[: args.latency_samples], config, AgentConfig(lookahead_stages=args.lookahead)
    )
    ratios["latency_same_state"] = same.compute_ms["residual"].mean / same.compute_ms["full"].mean
    r_s, f_s = same.compute_ms["residual"], same.compute_ms["full"]
    print(
        f"update replanning compute on identical inputs ({r_s.n} update cycles, median of 15 runs each, "
        f"GC paused): RoboAssist {r_s.mean:.3f}/{r_s.p95:.3f} ms mean/p95, "
        f"FullReplan {f_s.mean:.3f}/{f_s.p95:.3f} ms -> {ratios['latency_same_state']:.2f}x"
    )
    print("the same update cycles, RoboAssist / FullReplan (ratio of sums, 95% bootstrap):")
    for line in same_state_lines(same, config):
        print(line)
    print()
    for rep in reports:
        print(f"failures {rep.method}: {rep.failures}")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(
                {
                    "reports": [asdict(r) for r in reports],
                    "ratios": ratios,
                    "paired_ratios": {k: asdict(v) for k, v in paired.items()},
                    "wall_s": wall,
                },
                fh,
                indent=2,
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
