"""Whole-body control benchmark, in real MuJoCo physics on the G1 with Inspire hands.

Run: ``.venv/bin/python bench/control.py [--quick]`` (CPU only; ~3 min, ``--quick`` ~1 min).

Prints: policy inference ms/call; one control tick (policy + PD x 10 physics steps) vs one physics
step; closed-loop real-time factor while walking; walking distance and velocity tracking at
vx = 0.5 m/s; IK ms/solve (arm, arm + waist, both arms); IK at every table of the operating room
with and without table avoidance (ms/solve, targets reached, and the forearm/hand's closest approach
to the top, negative = inside it, for palm targets above and below the top); navigation success and
time over seeded runs; and the envelope of arm poses the locomotion policy tolerates while standing
and walking (both arms at the same shoulder pitch / elbow, held by the whole-body controller), with the
policy's observation of the overridden joints masked (default) and unmasked.
"""

from __future__ import annotations

import argparse
import itertools
import math
import platform
import time

import mink
import mujoco
import numpy as np

import roboassist_vla.sim  # noqa: F401  (MUJOCO_GL before mujoco renders)
from roboassist_vla.control import (
    ArmIK,
    ArmIKConfig,
    IKResult,
    PalmTarget,
    Pose2D,
    RobotFell,
    VelocityCommand,
    WholeBodyCommand,
    WholeBodyConfig,
    WholeBodyController,
    go_to,
)
from roboassist_vla.control.obstacle_limit import ObstacleLimit
from roboassist_vla.envs.base import READY_POSE
from roboassist_vla.sim.poses import apply_pose
from roboassist_vla.sim.robot import PELVIS_HEIGHT, G1Config
from roboassist_vla.sim.scene.operating_room import (
    OperatingRoomConfig,
    build_operating_room,
    set_base_pose,
    table_station,
)
from roboassist_vla.sim.stage import StageConfig, build_stage

TICK_HZ = 50


def _ms(samples: list[float]) -> str:
    a = np.asarray(samples) * 1e3
    return f"median {np.median(a):.3f} ms, p99 {np.percentile(a, 99):.3f} ms"


def bench_costs(model: mujoco.MjModel, wbc: WholeBodyController, data: mujoco.MjData) -> None:
    wbc.reset(data, seed=0)
    policy = wbc.policy
    obs = policy.observation(data, VelocityCommand(0.5))
    infer = []
    for _ in range(2000):
        start = time.perf_counter()
        policy.infer(obs)
        infer.append(time.perf_counter() - start)
    print(f"policy inference (ONNX, 1 thread): {_ms(infer)} per call")

    wbc.reset(data, seed=0)
    ticks, physics = [], []
    walk = WholeBodyCommand(VelocityCommand(0.5))
    shadow = mujoco.MjData(model)
    for _ in range(5 * TICK_HZ):
        start = time.perf_counter()
        wbc.step(data, walk)
        ticks.append(time.perf_counter() - start)
        # The same 10 physics steps from the same walking state, with the controls held: physics alone.
        mujoco.mj_copyData(shadow, model, data)
        start = time.perf_counter()
        for _ in range(policy.decimation):
            mujoco.mj_step(model, shadow)
        physics.append((time.perf_counter() - start) / policy.decimation)
    tick, step = float(np.median(ticks)), float(np.median(physics))
    print(f"one physics step (2 ms) while walking: {_ms(physics)}")
    print(
        f"one control tick (policy + 10 x (PD + physics step)) while walking: {_ms(ticks)}; "
        f"control share {1e3 * (tick - policy.decimation * step):.3f} ms = "
        f"{100 * (1 - policy.decimation * step / tick):.0f} % of the tick"
    )
    print(f"closed-loop real-time factor while walking (no cameras): {1.0 / TICK_HZ / np.mean(ticks):.1f}x")
    kinematic = WholeBodyController(model, wbc.robot, WholeBodyConfig(base_mode="kinematic"))
    kinematic.reset(data)
    start = time.perf_counter()
    for _ in range(5 * TICK_HZ):
        kinematic.step(data, walk)
    per_tick = (time.perf_counter() - start) / (5 * TICK_HZ)
    print(f"kinematic-base mode (no policy, no balance): real-time factor {1.0 / TICK_HZ / per_tick:.1f}x")


def bench_standing(model: mujoco.MjModel, names, wbc: WholeBodyController, data: mujoco.MjData) -> None:
    """The issue's balance check: 20 s standing over seeds, arms at rest and palms in a manipulation pose."""
    ik = ArmIK(model, names)
    for label, palms in (("arms at rest", None), ("palms 0.3 m ahead at +0.1 m", (0.3, 0.2, 0.1))):
        results = []
        for seed in range(3):
            wbc.reset(data, seed=seed)
            pose: dict[str, float] = {}
            if palms is not None:
                x, y, z = palms
                pose = ik.solve(
                    data.qpos, [PalmTarget("right", (x, -y, z)), PalmTarget("left", (x, y, z))]
                ).joint_targets
            try:
                for _ in range(20 * TICK_HZ):
                    wbc.step(data, WholeBodyCommand(joint_targets=pose))
                state = wbc.base_state(data)
                results.append(f"seed {seed} up, drift {math.hypot(state.x, state.y):.2f} m")
            except RobotFell as err:
                results.append(f"seed {seed} FELL@{err.time:.1f}s")
        print(f"stand 20 s, {label}: " + "; ".join(results))


def bench_walking(wbc: WholeBodyController, data: mujoco.MjData, seeds: range) -> None:
    distances, ratios = [], []
    for seed in seeds:
        wbc.reset(data, seed=seed)
        xs = []
        for _ in range(5 * TICK_HZ):
            wbc.step(data, WholeBodyCommand(VelocityCommand(0.5)))
            xs.append(wbc.base_state(data).x)
        distances.append(xs[-1] - xs[0])
        ratios.append((xs[-1] - xs[TICK_HZ - 1]) / 4.0 / 0.5)  # steady state: seconds 1-5
    print(
        f"walk vx=0.5 m/s for 5 s over {len(seeds)} seeds: distance {np.mean(distances):.2f} m "
        f"(min {np.min(distances):.2f}), steady-state tracking {100 * np.mean(ratios):.0f} % of command"
    )


def bench_ik(model: mujoco.MjModel, names, data: mujoco.MjData, wbc: WholeBodyController) -> None:
    wbc.reset(data)
    cases = {
        "right arm, 18 targets 0.25-0.35 m ahead": (ArmIKConfig(), False),
        "right arm + waist, same targets": (ArmIKConfig(use_waist=True), False),
        "both arms, mirrored targets": (ArmIKConfig(), True),
    }
    grid = list(itertools.product((0.25, 0.3, 0.35), (0.12, 0.22), (0.0, 0.1, 0.2)))
    for label, (cfg, both) in cases.items():
        ik = ArmIK(model, names, cfg)
        times, iters, worst = [], [], 0.0
        for _ in range(5):
            for x, y, z in grid:
                targets = [PalmTarget("right", (x, -y, z))] + (
                    [PalmTarget("left", (x, y, z))] if both else []
                )
                start = time.perf_counter()
                result = ik.solve(data.qpos, targets)
                times.append(time.perf_counter() - start)
                iters.append(result.iterations)
                worst = max(worst, *result.position_error.values())
        print(
            f"IK {label}: {_ms(times)} per solve, {np.mean(iters):.1f} iterations, "
            f"worst residual {worst * 1e3:.2f} mm"
        )


def _forearm_hand_clearance(ik: ArmIK, qpos: np.ndarray, result: IKResult, top: int) -> float:
    """Smallest signed distance (m, negative: inside) from the right forearm/hand's colliding geoms to
    ``top`` at the solution, measured as the table avoidance measures it."""
    ik.base_pose(ik.apply(qpos, result))  # forward kinematics of the IK's own data at the solution
    moving = ik.moving_geoms(ik.active_joints(["right"]))
    return float(np.min(ObstacleLimit(ik.model, moving, [top], 0.0, 1.0).distances(ik.configuration.data)))


def bench_ik_tables(repeats: int) -> None:
    """The task scenes' mocap robot at each table's station, ready pose, right palm targets."""
    model, scene = build_operating_room(
        OperatingRoomConfig(robot=G1Config(floating_base=False, onboard_cameras=False))
    )
    tops = tuple(t.top_geom for t in scene.tables.values())
    down = tuple(mink.SO3.from_x_radians(-math.pi / 2.0).wxyz.tolist())  # the experts' top grasp
    above = list(itertools.product((0.3, 0.4), (-0.2, -0.1), (0.06, 0.15)))
    below = list(itertools.product((0.3, 0.35, 0.45), (-0.2, -0.1), (-0.03, -0.08)))
    print(f"IK at the tables (nv={model.nv}; {len(above)} palm-down targets 6-15 cm above the top, "
          f"{len(below)} position targets 3-8 cm below it, per table):")  # fmt: skip
    for name, table in scene.tables.items():
        data = mujoco.MjData(model)
        set_base_pose(model, data, table_station(table.config, scene.config.station_distance))
        apply_pose(model, data, READY_POSE)
        z, top = table.top_z - PELVIS_HEIGHT, model.geom(table.top_geom).id
        for label, obstacles in (("plain", ()), ("table avoidance", tops)):
            ik = ArmIK(model, scene.robot, ArmIKConfig(obstacle_geoms=obstacles), mocap_source=data)
            cases = {"above": [(p, down) for p in above], "below": [(p, None) for p in below]}
            row = []
            for kind, targets in cases.items():
                times, closest, reached = [], math.inf, 0
                for _ in range(repeats):
                    for (x, y, dz), orientation in targets:
                        target = [PalmTarget("right", (x, y, z + dz), orientation)]
                        start = time.perf_counter()
                        result = ik.solve(data.qpos, target)
                        times.append(time.perf_counter() - start)
                        reached += result.reachable
                        closest = min(closest, _forearm_hand_clearance(ik, data.qpos, result, top))
                row.append(f"{kind}: {_ms(times)}, reached {reached // repeats}/{len(targets)}, "
                           f"closest approach {100 * closest:+.1f} cm")  # fmt: skip
            print(f"  {name:<16} {label:<15} " + "; ".join(row))


def bench_navigation(wbc: WholeBodyController, data: mujoco.MjData, runs: int) -> None:
    rng = np.random.default_rng(0)
    ok, durations, pos_err, yaw_err = 0, [], [], []
    for seed in range(runs):
        angle = rng.uniform(-math.pi, math.pi)
        goal = Pose2D(2.0 * math.cos(angle), 2.0 * math.sin(angle), rng.uniform(-math.pi, math.pi))
        wbc.reset(data, seed=seed)
        try:
            result = go_to(wbc, data, goal, timeout=20.0)
        except RobotFell:
            continue
        if result.arrived:
            ok += 1
            durations.append(result.duration)
            pos_err.append(result.position_error)
            yaw_err.append(abs(result.heading_error))
    print(
        f"navigation to random goals 2 m away (random heading), {runs} seeded runs: {ok}/{runs} arrived; "
        f"time {np.mean(durations):.1f} s (max {np.max(durations):.1f}); final error "
        f"{1e2 * np.mean(pos_err):.1f} cm (max {1e2 * np.max(pos_err):.1f}), "
        f"{math.degrees(np.mean(yaw_err)):.1f} deg (max {math.degrees(np.max(yaw_err)):.1f})"
    )


def _hold(
    wbc: WholeBodyController, data: mujoco.MjData, pose: dict[str, float], vx: float, seconds: float
) -> str:
    wbc.reset(data, seed=0)
    try:
        for _ in range(round(seconds * TICK_HZ)):
            wbc.step(data, WholeBodyCommand(VelocityCommand(vx), joint_targets=pose))
    except RobotFell as err:
        return f"FELL@{err.time:.1f}s"
    q = data.qpos[wbc.policy.qpos_idx]
    error = max(abs(q[wbc._joint_slot[j]] - v) for j, v in pose.items())
    return f"up dx={wbc.base_state(data).x:+.2f} err={error:.2f}"


def bench_envelope(model: mujoco.MjModel, names, quick: bool) -> None:
    pitches = (0.2, -0.3, -0.6, -0.9) if not quick else (0.2, -0.6)
    elbows = (0.6, 0.2, -0.2) if not quick else (0.6, 0.2)
    seconds = 4.0
    print(
        f"arm envelope: both shoulders' pitch x elbow held for {seconds:.0f} s (rest: pitch 0.2, elbow 0.6; "
        "negative pitch = arm raised forward, lower elbow = straighter arm); dx = base drift (m), "
        "err = worst joint tracking error (rad)"
    )
    for mask in (True, False):
        wbc = WholeBodyController(model, names, WholeBodyConfig(mask_overridden_joints=mask))
        data = mujoco.MjData(model)
        print(f"  policy observation of the overridden joints {'masked (default)' if mask else 'unmasked'}:")
        for pitch, elbow in itertools.product(pitches, elbows):
            pose = {f"{s}_shoulder_pitch_joint": pitch for s in ("left", "right")}
            pose |= {f"{s}_elbow_joint": elbow for s in ("left", "right")}
            stand, walk = _hold(wbc, data, pose, 0.0, seconds), _hold(wbc, data, pose, 0.5, seconds)
            print(f"    pitch {pitch:+.1f} elbow {elbow:+.1f}: standing {stand:<24} walking 0.5 m/s {walk}")


def bench_palm_envelope(model: mujoco.MjModel, names) -> None:
    """Both palms held at IK targets (x ahead, +-0.2 m aside, z above the pelvis) for 5 s while standing."""
    ik = ArmIK(model, names)
    print("palm envelope: both palms at (x, +-0.2, z) in the pelvis frame, ramped in 1 s, held 5 s standing")
    for mask in (True, False):
        wbc = WholeBodyController(model, names, WholeBodyConfig(mask_overridden_joints=mask))
        data = mujoco.MjData(model)
        rows = []
        for x, z in itertools.product((0.25, 0.3, 0.35, 0.4), (0.0, 0.1, 0.2)):
            wbc.reset(data, seed=0)
            result = ik.solve(data.qpos, [PalmTarget("right", (x, -0.2, z)), PalmTarget("left", (x, 0.2, z))])
            if not result.reachable:
                rows.append(f"x={x:.2f} z={z:.1f}: unreachable")
                continue
            start = {j: float(data.qpos[model.jnt_qposadr[model.joint(j).id]]) for j in result.joint_targets}
            try:
                for tick in range(6 * TICK_HZ):
                    a = min(1.0, tick / TICK_HZ)
                    pose = {j: start[j] + a * (v - start[j]) for j, v in result.joint_targets.items()}
                    wbc.step(data, WholeBodyCommand(joint_targets=pose))
                state = wbc.base_state(data)
                rows.append(f"x={x:.2f} z={z:.1f}: up, drift {math.hypot(state.x, state.y):.2f} m")
            except RobotFell as err:
                rows.append(f"x={x:.2f} z={z:.1f}: FELL@{err.time:.1f}s")
        print(f"  {'masked (default)' if mask else 'unmasked'}: " + "; ".join(rows))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer seeds and envelope cells")
    args = parser.parse_args()
    print(
        f"{platform.processor() or platform.machine()}, mujoco {mujoco.__version__}, "
        f"python {platform.python_version()}"
    )
    model, names = build_stage(StageConfig(robot=G1Config(onboard_cameras=False)))
    data = mujoco.MjData(model)
    wbc = WholeBodyController(model, names)
    bench_costs(model, wbc, data)
    bench_walking(wbc, data, range(2 if args.quick else 5))
    if not args.quick:
        bench_standing(model, names, wbc, data)
    bench_ik(model, names, data, wbc)
    bench_ik_tables(1 if args.quick else 3)
    bench_navigation(wbc, data, 5 if args.quick else 20)
    bench_envelope(model, names, args.quick)
    bench_palm_envelope(model, names)


if __name__ == "__main__":
    main()
