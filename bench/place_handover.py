"""Scripted-expert benchmark: success rate of the place and handover experts.

Run: ``.venv/bin/python bench/place_handover.py [--episodes 50] [--tasks place,handover]
[--classes gauze,bottle] [--workers 2] [--no-finish] [--per-episode]`` (CPU only, state observations,
no rendering).

Per task and held object class: successes over seeded episodes (seeds 0..N-1) with the 95% Wilson
interval, as the env reports them (its predicate held at some step, which terminates the episode);
then the stricter ``at end``: the episode is run on until the expert has retracted and waited, and
the predicate must still hold (the released object stayed put). Also the start kind (closed grasp or
open palm, :mod:`roboassist_vla.envs.in_hand`), the mean control steps to success (30 fps), wall ms
per control step and, for failures, the expert's phase and the last check record's failing fields.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from collections import Counter
from concurrent.futures import ProcessPoolExecutor

import roboassist_vla.sim  # noqa: F401  (MUJOCO_GL before mujoco is imported)
from roboassist_vla.data.experts import RolloutResult, ScriptedExpert, run_expert_episode
from roboassist_vla.data.experts.bimanual_handover import handover_expert
from roboassist_vla.data.experts.bimanual_place import place_expert
from roboassist_vla.envs.in_hand import IN_HAND_CLASSES, start_kind
from roboassist_vla.envs.registration import EPISODE_STEPS
from roboassist_vla.envs.tasks import HandoverEnv, PlaceEnv
from roboassist_vla.eval.statistics import wilson_interval

# task -> (env class, expert factory: the two-hand expert for a two-hand class)
TASKS = {"place": (PlaceEnv, place_expert), "handover": (HandoverEnv, handover_expert)}


# Per worker process: one environment and expert per (task, class), built on first use.
_WORKER_ENVS: dict[tuple[str, str], tuple[PlaceEnv | HandoverEnv, ScriptedExpert]] = {}


def _run_one(args: tuple[str, str, int, bool]) -> RolloutResult:
    task, name, seed, finish = args
    if (task, name) not in _WORKER_ENVS:
        env_cls, expert_cls = TASKS[task]
        env = env_cls(name, obs_type="state")
        _WORKER_ENVS[task, name] = (env, expert_cls(env))
    env, expert = _WORKER_ENVS[task, name]
    return run_expert_episode(env, expert, seed, EPISODE_STEPS[task], finish=finish)


def bench(
    task: str, name: str, episodes: int, pool: ProcessPoolExecutor, finish: bool, per_episode: bool
) -> list[RolloutResult]:
    """Seeds 0..episodes-1 of one task and class; with ``per_episode`` a line per finished episode."""
    results = []
    for r in pool.map(_run_one, [(task, name, seed, finish) for seed in range(episodes)]):
        results.append(r)
        if per_episode:
            line = f"  {task} {name} seed {r.seed:3d}: success {r.success!s:5s} end {r.success_at_end!s:5s}"
            print(f"{line} steps {r.steps:3d} phase {r.phase}", flush=True)
    return results


def report(task: str, name: str, results: list[RolloutResult], wall: float, finish: bool) -> str:
    n = len(results)
    ok, end = sum(r.success for r in results), sum(r.success_at_end for r in results)
    won = [r for r in results if r.success] or results
    steps = sum(r.steps for r in won) / len(won)
    ms = sum(r.ms_per_step * r.steps for r in results) / sum(r.steps for r in results)
    failed = [r for r in results if not r.success]
    where = Counter(r.phase for r in failed)
    # The check's fields that failed: a False condition, or a violation flag that is True.
    why = Counter(
        k
        for r in failed
        for k, v in r.check.items()
        if (v is True if k == "omega_violation" else v is False) and k != "success"
    )
    fail = ", ".join(f"{p}: {c}" for p, c in where.most_common()) or "-"
    kind = start_kind(name) if name in IN_HAND_CLASSES else "hands"  # a two-hand class: in both hands
    false = ", ".join(f"{k}: {c}" for k, c in why.most_common()) or "-"
    return (
        f"{task:9s} {name:20s} {kind:6s} {ok:3d}/{n:<3d} {wilson_interval(ok, n)!s:26s} "
        + (f"at end {end:3d}/{n:<3d} {wilson_interval(end, n)!s:26s} " if finish else "at end -  ")
        + f"len {steps:5.1f}  {ms:5.1f} ms/step  "
        f"wall {wall:5.1f} s  failures end in [{fail}], false: [{false}]"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=50)
    parser.add_argument("--tasks", default=",".join(TASKS))
    parser.add_argument("--classes", default=",".join(IN_HAND_CLASSES))
    parser.add_argument("--workers", type=int, default=min(2, os.cpu_count() or 1))
    parser.add_argument("--no-finish", dest="finish", action="store_false",
                        help="stop each episode at success (no 'at end' check)")  # fmt: skip
    parser.add_argument("--per-episode", action="store_true", help="a line per finished episode")
    args = parser.parse_args()
    tasks = [t.strip() for t in args.tasks.split(",") if t.strip()]
    for t in tasks:
        if t not in TASKS:
            parser.error(f"--tasks: unknown task {t!r}, expected some of {list(TASKS)}")
    names = [c.strip() for c in args.classes.split(",") if c.strip()]
    print(f"place/handover experts, {args.episodes} seeded episodes per task and class, {args.workers} "
          f"worker(s), {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs")  # fmt: skip
    print(f"{'task':9s} {'class':20s} {'start':6s} {'succ':7s} {'rate [95% Wilson]':26s}")
    with ProcessPoolExecutor(args.workers) as pool:
        for task in tasks:
            for name in names:
                start = time.perf_counter()
                results = bench(task, name, args.episodes, pool, args.finish, args.per_episode)
                print(report(task, name, results, time.perf_counter() - start, args.finish), flush=True)


if __name__ == "__main__":
    main()
