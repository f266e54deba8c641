"""Deployment benchmark: seeded full procedures on the walking G1, per skill source.

Run: ``.venv/bin/python bench/deploy.py [--n=20] [--sources='[scripted]'] [--base=walking]`` plus any
``roboassist deploy`` setting under ``--deploy.*`` (e.g. ``--deploy.objects='[gauze]'``). CPU only, no
rendering (``--deploy.rerun.enabled=false``); each run is a whole ``runtime.deployment.Deployment`` of
the configured procedure (default: the paper's example, instrument + gauze, one order update).

Per source: full-procedure success by the paper's definition with the 95% Wilson interval; simulated
time per completed delivery; real-time factor (simulated / wall seconds, all runs); the agent's
replanning latency per request update (wall clock, accept -> revised queue committed), median and p95;
how the failures ended (their first failure line).
"""

from __future__ import annotations

import time
from collections import Counter
from dataclasses import dataclass, field, replace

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
    deploy: DeploymentConfig = field(
        default_factory=lambda: DeploymentConfig(rerun=RerunConfig(enabled=False))
    )


def run_source(cfg: DeployBenchConfig, source: str) -> list[DeploymentResult]:
    results = []
    for seed in range(cfg.first_seed, cfg.first_seed + cfg.n):
        dcfg = replace(cfg.deploy, seed=seed, skills=replace(cfg.deploy.skills, source=source))
        r = Deployment(dcfg).run()
        results.append(r)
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
        f"(n={len(latency)}); failures {dict(why) or '-'}"
    )


def main(argv: list[str] | None = None) -> None:
    cfg = draccus.parse(DeployBenchConfig, args=argv)
    wall = time.perf_counter()
    lines = [summary(source, run_source(cfg, source)) for source in cfg.sources]
    setup = f"{cfg.deploy.procedure} {list(cfg.deploy.objects)}, base {cfg.deploy.base}, n={cfg.n} per source"
    print(f"\n{setup} ({time.perf_counter() - wall:.0f} s wall)")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
