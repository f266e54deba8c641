"""Deployment benchmark: seeded full procedures on the walking G1, per skill source.

Run: ``.venv/bin/python bench/deploy.py [--n=20] [--sources='[scripted]'] [--base=walking]`` plus any
``roboassist deploy`` setting under ``--deploy.*`` (e.g. ``--deploy.objects='[gauze]'``). CPU only, no
rendering (``--deploy.rerun.enabled=false``); each run is a whole ``runtime.deployment.Deployment`` of
the configured procedure (default: the paper's example, instrument + gauze, one order update).

Per source: full-procedure success by the paper's definition with the 95% Wilson interval; simulated
time per completed delivery; real-time factor (simulated / wall seconds, all runs); the agent's
replanning latency per request update (wall clock, accept -> revised queue committed), median and p95;
how the failures ended (their first failure line); per skill, how many runs completed and the most
common failure details (their words before the first number). One JSON row per run (seed, source,
outcome, deliveries, timings, the skill timeline) goes to ``--rows`` so that any number can be
recomputed.
"""

from __future__ import annotations

import json
import re
import time
from collections import Counter
from dataclasses import dataclass, field, replace
from pathlib import Path

import draccus
import numpy as np

import roboassist_vla.sim  # noqa: F401  (MUJOCO_GL before mujoco is imported)
from roboassist_vla.eval.statistics import wilson_interval
from roboassist_vla.runtime.deployment import Deployment, DeploymentResult
from roboassist_vla.runtime.deployment_config import DeploymentConfig, RerunConfig


@dataclass
class DeployBenchConfig:
    n: int = 20
    first_seed: int = 0
    sources: tuple[str, ...] = ("scripted",)
    rows: Path = Path("outputs/bench/deploy.jsonl")
    deploy: DeploymentConfig = field(
        default_factory=lambda: DeploymentConfig(rerun=RerunConfig(enabled=False))
    )


def row(source: str, r: DeploymentResult) -> dict:
    """One run as a JSON row."""
    return {
        "seed": r.cfg.seed, "source": source, "success": r.success, "failure": r.failure,
        "deliveries": [[o, m, t] for o, m, t in r.deliveries], "sim_s": r.sim_time_s, "wall_s": r.wall_time_s,
        "update_latency_s": [u.latency_s for u in r.updates],
        "skills": [[k.skill, k.start, k.end, k.status, k.detail] for k in r.timeline],
        "latches": [[t, reason] for t, reason in r.latches],
        "perception_agreement": r.perception_agreement,
    }  # fmt: skip


def run_source(cfg: DeployBenchConfig, source: str) -> list[DeploymentResult]:
    results = []
    for seed in range(cfg.first_seed, cfg.first_seed + cfg.n):
        dcfg = replace(cfg.deploy, seed=seed, skills=replace(cfg.deploy.skills, source=source))
        r = Deployment(dcfg).run()
        results.append(r)
        with cfg.rows.open("a") as f:
            f.write(json.dumps(row(source, r)) + "\n")
        done = ", ".join(f"{o} {t:.0f} s" for o, _, t in r.deliveries) or "none"
        outcome = "SUCCESS" if r.success else f"FAILURE ({r.failure})"
        print(f"{source:10s} seed {seed:3d} {outcome}; deliveries {done}; sim {r.sim_time_s:.0f} s, "
              f"wall {r.wall_time_s:.0f} s", flush=True)  # fmt: skip
    return results


def summary(source: str, results: list[DeploymentResult]) -> str:
    ok = sum(r.success for r in results)
    sim = sum(r.sim_time_s for r in results)
    wall = sum(r.wall_time_s for r in results)
    per_delivery = [r.sim_time_s / len(r.deliveries) for r in results if r.deliveries]
    latency = [u.latency_s for r in results for u in r.updates if u.latency_s is not None]
    p50, p95 = (np.percentile(latency, [50, 95]) * 1e3) if latency else (float("nan"), float("nan"))
    why = Counter(r.failure.split(":")[0].split("[")[0].strip() for r in results if not r.success)
    return (
        f"{source}: success {ok}/{len(results)} {wilson_interval(ok, len(results))}; sim time per delivery "
        f"{np.mean(per_delivery) if per_delivery else float('nan'):.1f} s (runs with deliveries); "
        f"real-time factor {sim / wall:.2f}; agent update latency median {p50:.2f} ms, p95 {p95:.2f} ms "
        f"(n={len(latency)}); failures {dict(why) or '-'}\n" + skill_breakdown(results)
    )


def skill_breakdown(results: list[DeploymentResult]) -> str:
    """Per skill: completed / finished over all runs, and the three most common failure details."""
    done: Counter[str] = Counter()
    finished: Counter[str] = Counter()
    details: dict[str, Counter[str]] = {}
    for r in results:
        for k in r.timeline:
            skill = k.skill
            finished[skill] += 1
            if k.status == "completed":
                done[skill] += 1
            else:
                kind = re.split(r"[-0-9(]", k.detail, maxsplit=1)[0].strip()
                details.setdefault(skill, Counter())[kind] += 1
    lines = []
    for skill in sorted(finished):
        common = "; ".join(f"{n}x {d}" for d, n in details.get(skill, Counter()).most_common(3))
        lines.append(
            f"  {skill}: {done[skill]}/{finished[skill]} completed" + (f" ({common})" if common else "")
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    cfg = draccus.parse(DeployBenchConfig, args=argv)
    # This run's rows only (the benchmark does not resume; rows of an earlier run would mix in).
    cfg.rows.parent.mkdir(parents=True, exist_ok=True)
    cfg.rows.write_text("")
    wall = time.perf_counter()
    lines = [summary(source, run_source(cfg, source)) for source in cfg.sources]
    setup = f"{cfg.deploy.procedure} {list(cfg.deploy.objects)}, base {cfg.deploy.base}, n={cfg.n} per source"
    print(f"\n{setup} ({time.perf_counter() - wall:.0f} s wall)")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
