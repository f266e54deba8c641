"""Navigation benchmark: walk to each table's approach pose in the seeded operating room.

Run: ``.venv/bin/python bench/navigation.py [--seeds 20] [--tour handover_table,operating_table,...]``
(CPU only, no rendering). Per seed the walking G1 of ``WorkflowEnv`` (RL locomotion, L1 regulation
on every command) starts at the sterile table and visits the tables of ``--tour`` in order, each
leg planned around the tables and the surgeon (``runtime/table_navigation.py``). Per table: arrivals
with the 95% Wilson interval, simulated time per leg, final position / heading error (targets: 5 cm,
5 deg), the smallest Ω_op clearance of the pelvis, falls; and the wall-clock real-time factor.
"""

from __future__ import annotations

import argparse
import time
from collections import defaultdict

import numpy as np

import roboassist_vla.sim  # noqa: F401  (MUJOCO_GL before mujoco is imported)
from roboassist_vla.control import RobotFell
from roboassist_vla.envs.workflow import WorkflowEnv
from roboassist_vla.eval.statistics import wilson_interval
from roboassist_vla.runtime.navigation_safety import L1VelocityRegulator
from roboassist_vla.runtime.table_navigation import walk_to_table
from roboassist_vla.safety.config import NavigationConfig
from roboassist_vla.safety.navigation_regulator import NavigationRegulator


def _camera_rate(env: WorkflowEnv):
    """A per-tick callback rendering the env's cameras whenever a 30 fps frame is due."""
    next_frame = [env.data.time]

    def on_tick() -> None:
        if env.data.time + 1e-9 >= next_frame[0]:
            env._observation()  # renders every camera of the env
            next_frame[0] += 1.0 / 30.0

    return on_tick


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--tour", default="handover_table,operating_table,sterile_table")
    parser.add_argument(
        "--render",
        default="",
        help="WxH: also render the global, head and wrist cameras at 30 fps (e.g. 96x96)",
    )
    args = parser.parse_args()
    tour = [t.strip() for t in args.tour.split(",") if t.strip()]
    cameras = ("global", "head", "wrist") if args.render else ()
    size = tuple(int(v) for v in args.render.split("x")) if args.render else (96, 96)
    # Ω_op is re-drawn at every seeded reset: L1 reads the env's current one at each tick.
    l1 = L1VelocityRegulator(lambda: env.omega, NavigationRegulator.from_config(NavigationConfig()))
    env = WorkflowEnv(
        obs_type="pixels_agent_pos" if cameras else "state",
        regulate=l1,
        cameras=cameras or ("global",),
        observation_width=size[0],
        observation_height=size[1],
    )
    legs: dict[str, list[dict]] = defaultdict(list)
    wall = time.perf_counter()
    sim = 0.0
    for seed in range(args.seeds):
        env.reset(seed=seed)
        for table in tour:
            start = env.data.time
            try:
                _, result = walk_to_table(
                    env.controller, env.data, env.sample.tables, table, env.omega,
                    on_tick=_camera_rate(env) if cameras else None,
                )  # fmt: skip
            except RobotFell:
                legs[table].append({"arrived": False, "fell": True})
                break
            path = np.array(result.path)[:, :2] if result.path else np.zeros((1, 2))
            legs[table].append({
                "arrived": result.arrived, "fell": False, "time": env.data.time - start,
                "pos": result.position_error, "yaw": abs(result.heading_error),
                "d_min": float(min(env.omega.clearance(p) for p in path)),
            })  # fmt: skip
        sim += env.data.time
    wall = time.perf_counter() - wall
    print(f"navigation in the operating room, {args.seeds} seeds, sterile table -> {' -> '.join(tour)}")
    for table in tour:
        rows = legs[table]
        ok = [r for r in rows if r["arrived"]]
        ci = wilson_interval(len(ok), len(rows))
        falls = sum(r["fell"] for r in rows)
        if ok:
            t = np.array([r["time"] for r in ok])
            pos = np.array([r["pos"] for r in ok]) * 100
            yaw = np.degrees([r["yaw"] for r in ok])
            dmin = min(r["d_min"] for r in ok)
            print(
                f"{table:16s} {len(ok):2d}/{len(rows):<2d} {ci!s:26s}"
                f" time {t.mean():5.1f} s (max {t.max():5.1f})"
                f"  error {pos.mean():4.1f} cm (max {pos.max():4.1f}), {yaw.mean():3.1f} deg"
                f" (max {yaw.max():3.1f})  min d {dmin:5.2f} m  falls {falls}"
            )
        else:
            print(f"{table:16s} 0/{len(rows)} arrived, falls {falls}")
    seen = f"3 cameras at {args.render}, 30 fps" if cameras else "no cameras"
    print(f"simulated {sim:.0f} s in {wall:.0f} s wall: real-time factor {sim / wall:.1f}x ({seen})")
    env.close()  # its renderers' GL contexts, before the interpreter tears EGL down


if __name__ == "__main__":
    main()
