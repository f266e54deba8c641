"""Scripted-expert benchmark: success rate of the per-object grasp expert in ``GraspEnv``.

Run: ``.venv/bin/python bench/experts.py [--episodes 50] [--classes bottle,syringe] [--workers 2]
[--hold_s 1.5]``
(CPU only, state observations, no rendering; ~1-2 min per class and core at 50 episodes).

Per object class: successes over seeded episodes (seeds 0..N-1) with the 95% Wilson interval, mean
episode length in control steps (30 fps; a successful episode ends at success, a failed one runs the
task's 240 steps), wall ms per control step (physics + IK + expert), and for the failures the phase
the expert had reached and the highest lift (m), which tell approach / grasp / lift failures apart;
and how many objects are still held ``--hold_s`` after the success (the env's predicate is met at the
lift itself; a skill that carries the object needs it to stay in the hand).
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from collections import Counter
from concurrent.futures import ProcessPoolExecutor

import roboassist_vla.sim  # noqa: F401  (MUJOCO_GL before mujoco is imported)
from roboassist_vla.data.experts import EpisodeResult, run_episode
from roboassist_vla.data.experts.grasp_experts import grasp_expert
from roboassist_vla.envs.registration import EPISODE_STEPS
from roboassist_vla.envs.tasks import GraspEnv
from roboassist_vla.eval.statistics import wilson_interval
from roboassist_vla.sim.scene.objects import OBJECT_CLASS_NAMES


def _run_chunk(args: tuple[str, list[int], float]) -> list[EpisodeResult]:
    name, seeds, hold_s = args
    env = GraspEnv(name, obs_type="state")
    expert = grasp_expert(env)
    hold_steps = round(hold_s / env.control_dt)
    try:
        return [run_episode(env, expert, s, EPISODE_STEPS["grasp"], hold_steps) for s in seeds]
    finally:
        env.close()


def bench_class(
    name: str, episodes: int, pool: ProcessPoolExecutor, workers: int, hold_s: float
) -> list[EpisodeResult]:
    seeds = list(range(episodes))
    chunks = [(name, seeds[i::workers], hold_s) for i in range(workers) if seeds[i::workers]]
    results = [r for chunk in pool.map(_run_chunk, chunks) for r in chunk]
    return sorted(results, key=lambda r: r.seed)


def report(name: str, results: list[EpisodeResult], wall: float) -> str:
    ok = sum(r.success for r in results)
    ci = wilson_interval(ok, len(results))
    steps = sum(r.steps for r in results) / len(results)
    ms = sum(r.ms_per_step * r.steps for r in results) / sum(r.steps for r in results)
    failures = [r for r in results if not r.success]
    where = Counter(r.phase for r in failures)
    lifted = sum(r.max_lift > 0.01 for r in failures)
    fail = ", ".join(f"{p}: {n}" for p, n in where.most_common()) or "-"
    checked = [r for r in results if r.held is not None]
    held = f"  still held later {sum(r.held for r in checked)}/{len(results)}" if checked else ""
    return (
        f"{name:20s} {ok:3d}/{len(results):<3d} {ci!s:28s} len {steps:6.1f}  {ms:5.1f} ms/step  "
        f"wall {wall:5.1f} s  failures end in [{fail}], {lifted} lifted > 1 cm{held}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=50)
    parser.add_argument("--classes", default=",".join(OBJECT_CLASS_NAMES))
    parser.add_argument("--workers", type=int, default=min(2, os.cpu_count() or 1))
    hold_help = "after success, run on this long (s) and count the objects still held"
    parser.add_argument("--hold_s", type=float, default=1.5, help=hold_help)
    args = parser.parse_args()
    if args.hold_s < 0:
        parser.error(f"--hold_s={args.hold_s} must be >= 0")
    names = [c.strip() for c in args.classes.split(",") if c.strip()]
    print(f"grasp expert, {args.episodes} seeded episodes per class, {args.workers} worker(s), "
          f"{platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, {_load()}")  # fmt: skip
    print(f"{'class':20s} {'succ':7s} {'rate [95% Wilson]':28s}")
    with ProcessPoolExecutor(args.workers) as pool:
        for name in names:
            start = time.perf_counter()
            results = bench_class(name, args.episodes, pool, args.workers, args.hold_s)
            print(report(name, results, time.perf_counter() - start), flush=True)
    print(f"done, {_load()}")


def _load() -> str:
    """The machine's load averages: wall times and ms/step are only comparable at a similar load."""
    one, five, fifteen = os.getloadavg()
    return f"load average {one:.1f}, {five:.1f}, {fifteen:.1f}"


if __name__ == "__main__":
    main()
