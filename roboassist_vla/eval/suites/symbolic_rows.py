"""Episode rows of the symbolic planner benchmark: one method on one seeded symbolic episode.

The episodes, methods and accounting are :mod:`roboassist_vla.eval.planner_benchmark`'s (same
draw per seed for every method, deterministic backend with o200k token counts, the explicit LLM
latency model); this module only flattens a result into a JSONL row.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from functools import partial
from typing import Any

from roboassist_vla.eval.episode_rows import run_rows
from roboassist_vla.eval.planner_benchmark import UPDATE_METRICS, BenchmarkSetup, accepted_update, run_one
from roboassist_vla.eval.suites.base import SuiteConfig, SuiteRun
from roboassist_vla.planner.latency_model import LLMLatencyModel
from roboassist_vla.planner.scenarios import SCENARIOS
from roboassist_vla.planner.symbolic_episode import draw_episode
from roboassist_vla.planner.workflow_knowledge import default_workflow


@dataclass
class SymbolicSuiteConfig(SuiteConfig):
    """A symbolic suite. Attributes (beside the seeds):
    procedure_id: one procedure of the workflow file for every trial (empty ⇒ drawn per seed).

    Planning calls cost the seconds of the default LLM latency model (``LLMLatencyModel()``), as in
    ``roboassist plan-bench``.
    """

    quick_episodes: int = 200
    procedure_id: str = ""


def setup(scenario: str, cfg: SymbolicSuiteConfig) -> BenchmarkSetup:
    """The benchmark cell of ``scenario`` with the suite's procedure and latency model."""
    episode = replace(SCENARIOS[scenario].config, latency=LLMLatencyModel(), procedure_id=cfg.procedure_id)
    return BenchmarkSetup(scenario, episode)


def symbolic_row(cell: BenchmarkSetup, method: str, seed: int) -> dict[str, Any]:
    """``method`` on ``seed``'s episode of ``cell``, as a row: outcome, the trial's objects in required
    order and how many were delivered in order, simulated completion time, update latency and
    post-update tokens (None without an accepted update), the whole trial's planning tokens."""
    workflow = default_workflow()
    t0 = time.perf_counter()
    r = run_one(method, seed, cell, workflow)
    wall = time.perf_counter() - t0
    needs = draw_episode(seed, cell.episode, workflow).procedure.needs
    updated = accepted_update(r)
    return {
        "procedure": r.procedure,
        "success": r.success,
        "failure": r.failure,
        "objects": [n.obj for n in needs],
        "delivered": len(r.deliveries),
        "end_time_s": r.end_time,
        "budget_s": r.budget_s,
        "update_accepted": updated,
        **{k: (f(r) if updated else None) for k, f in UPDATE_METRICS.items()},
        "planning_tokens": sum(c.tokens for c in r.planning_calls),
        "planning_calls": len(r.planning_calls),
        "wall_s": wall,
    }


def run_symbolic(
    name: str, scenario: str, cfg: SymbolicSuiteConfig, ctx: SuiteRun, methods: Sequence[str]
) -> tuple[list[int], list[dict[str, Any]]]:
    """Every (method, seed) of suite ``name`` on ``scenario``'s episodes through the resumable row
    runner; returns (the seeds, every row)."""
    seeds = cfg.seeds(ctx.quick)
    jobs = [(m, s) for m in methods for s in seeds]
    work = partial(symbolic_row, setup(scenario, cfg))
    rows = run_rows(
        ctx.folder, {"suite": name, **cfg.settings()}, jobs, work, ctx.workers, ctx.progress, name
    )
    return list(seeds), rows
