"""The approach episode: the G1 walks from the sterile table to the handover table, then toward the
surgeon, under L1 navigation regulation, while the surgeon works at the operating table.

This is the most complete slice of deployment that runs today (no planner or experts yet): the
operating room with a walking base, the RL locomotion policy and path follower, Ω_op from the
surgeon model, and every command through the safety arbiter
(:class:`~.supervised_whole_body.SupervisedWholeBody`: the L3 runtime supervisor with its latch,
and L1's α(d) on every base command), with a Rerun recording of it all (cameras, joints, base
path, d, α, speeds, the L3 latch). The second leg's goal
lies deliberately *inside* Ω_op, as if a planner asked for it: L1 must slow the robot down and hold
it at the boundary, which the report checks.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np

from roboassist_vla.control import (
    Footprint,
    PathFollower,
    PathPlannerConfig,
    Pose2D,
    WholeBodyCommand,
    WholeBodyConfig,
    WholeBodyController,
    plan_path,
)
from roboassist_vla.control.navigation import NavigationConfig as FollowerConfig
from roboassist_vla.runtime.supervised_whole_body import SupervisedWholeBody
from roboassist_vla.safety.clearance import ProtectedRegion
from roboassist_vla.safety.command import ZERO_BASE
from roboassist_vla.safety.config import NavigationConfig, SafetyConfig
from roboassist_vla.safety.navigation_regulator import NavigationRegulator
from roboassist_vla.sim.cameras import GLOBAL_CAMERA, HEAD_CAMERA, RIGHT_WRIST_CAMERA
from roboassist_vla.sim.exceptions import ConfigError
from roboassist_vla.sim.rendering import CameraRenderer, RenderConfig
from roboassist_vla.sim.robot import PELVIS_HEIGHT, G1Config
from roboassist_vla.sim.scene.operating_room import OperatingRoomConfig, build_operating_room, table_station
from roboassist_vla.sim.scene.surgeon import Surgeon, working_script
from roboassist_vla.viz import RolloutLogger


@dataclass
class ApproachEpisodeConfig:
    """The episode's settings, SI units. (Fields are described in comments, not an Attributes list:
    draccus 0.11 mistakes ``name: text`` lines of a class docstring for the field definitions.)"""

    # Randomizes the scene (objects, lights, surgeon, camera jitter) and the start pose noise.
    seed: int = 0
    # Simulated-time budgets of the two legs; the approach ends earlier once L1 holds the robot.
    walk_timeout_s: float = 25.0
    approach_timeout_s: float = 20.0
    # How far inside Ω_op the approach goal is put, and the pelvis gap to a table edge at a station.
    approach_depth_m: float = 0.3
    station_gap_m: float = 0.35
    # L1's α family and limits; the path follower's planar speed can reach hypot(0.5, 0.25) m/s.
    l1: NavigationConfig = field(default_factory=lambda: NavigationConfig(max_speed_mps=0.6))
    # One Rerun frame every this many 50 Hz control ticks (5 -> 10 fps), of these cameras, at this size.
    log_every_ticks: int = 5
    cameras: tuple[str, ...] = (GLOBAL_CAMERA, HEAD_CAMERA, RIGHT_WRIST_CAMERA)
    render: RenderConfig = field(default_factory=lambda: RenderConfig(width=320, height=240))

    def __post_init__(self) -> None:
        for name in ("walk_timeout_s", "approach_timeout_s", "approach_depth_m", "station_gap_m"):
            if not getattr(self, name) > 0.0:
                raise ConfigError(f"episode.{name}", getattr(self, name), "> 0")
        if self.log_every_ticks < 1:
            raise ConfigError("episode.log_every_ticks", self.log_every_ticks, "an integer >= 1")


# Below this commanded speed (m/s) the robot stands still in practice: the linear α ramp reaches 0
# only at d_stop, so L1 holds the robot by making the command vanish as d -> d_stop.
HELD_SPEED_MPS = 0.02


@dataclass
class LegResult:
    name: str
    goal: tuple[float, float, float]
    arrived: bool
    duration_s: float
    position_error_m: float
    min_clearance_m: float
    final_clearance_m: float
    slowed_ticks: int  # ticks with 0 < α < 1
    held_ticks: int  # ticks where L1 brought the command below HELD_SPEED_MPS
    last_second_motion_m: float  # how far the pelvis moved over the leg's last second


@dataclass
class ApproachReport:
    legs: list[LegResult]
    sim_time_s: float
    wall_time_s: float
    control_ms_per_tick: float
    render_ms_per_frame: float
    frames_logged: int
    fell: bool
    l3_latched_ticks: int = 0  # control ticks the L3 supervisor was latched (it stops the robot)
    notes: list[str] = field(default_factory=list)

    @property
    def real_time_factor(self) -> float:
        return self.sim_time_s / self.wall_time_s if self.wall_time_s > 0 else math.inf


def _goal_inside(region: ProtectedRegion, start: np.ndarray, target: np.ndarray, depth: float) -> np.ndarray:
    """The point on the segment start -> target where Ω_op's clearance is -``depth`` (bisection)."""
    lo, hi = 0.0, 1.0
    for _ in range(40):
        mid = (lo + hi) / 2.0
        if region.clearance(start + mid * (target - start)) > -depth:
            lo = mid
        else:
            hi = mid
    return start + hi * (target - start)


class _Episode:
    """One episode's world, controller, regulator and bookkeeping."""

    def __init__(self, cfg: ApproachEpisodeConfig) -> None:
        self.cfg = cfg
        layout = OperatingRoomConfig().tables
        self.layout = layout
        self.start = table_station(layout.sterile_table, cfg.station_gap_m)
        self.handover = table_station(layout.handover_table, cfg.station_gap_m)
        robot = G1Config(
            floating_base=True, base_pos=(self.start.x, self.start.y, PELVIS_HEIGHT), base_yaw=self.start.yaw
        )
        scene_cfg = OperatingRoomConfig(robot=robot, timestep=0.002)
        self.model, self.info = build_operating_room(scene_cfg, seed=cfg.seed)
        self.data = mujoco.MjData(self.model)
        self.surgeon = Surgeon(self.model, self.info.surgeon, scene_cfg.surgeon, layout.operating_table)
        self.script = working_script()
        self.region = self.surgeon.protected_region()
        # L1 runs inside the arbiter (not on the controller's hook: α would apply twice).
        self.controller = WholeBodyController(self.model, self.info.robot, WholeBodyConfig())
        self.controller.reset(self.data, seed=cfg.seed)
        self.safety = SupervisedWholeBody(self.controller, self.region, SafetyConfig(navigation=cfg.l1))
        self.l1 = NavigationRegulator.from_config(cfg.l1)  # the arbiter's α(d), re-evaluated for the log
        self.last: tuple[float, float, float, float] | None = None  # d, α, nominal and commanded speed
        self.latched_ticks = 0
        self.ticks = 0
        self.control_s = 0.0
        self.render_s = 0.0
        self.frames = 0
        self.trail: list[tuple[float, float, float]] = []

    def log(self, logger: RolloutLogger | None, renderer: CameraRenderer | None) -> None:
        if logger is None or self.ticks % self.cfg.log_every_ticks:
            return
        d = self.data
        logger.set_time(d.time, self.ticks)
        if renderer is not None:
            t = time.perf_counter()
            images = {c: renderer.rgb(d, c) for c in self.cfg.cameras}
            self.render_s += time.perf_counter() - t
            logger.log_images(images)
            self.frames += 1
        joints = self.info.robot.body_joints
        qadr = [self.model.joint(j).qposadr[0] for j in joints]
        logger.log_joints(joints, d.qpos[qadr])
        pelvis = d.body("pelvis").xpos
        self.trail.append((float(pelvis[0]), float(pelvis[1]), 0.02))
        logger.log_base(np.asarray(self.trail))
        if self.last is not None:
            clearance, alpha, nominal, commanded = self.last
            logger.log_scalar("safety/l1/clearance_m", clearance)
            logger.log_scalar("safety/l1/alpha", alpha)
            logger.log_scalar("safety/l1/speed_nominal_mps", nominal)
            logger.log_scalar("safety/l1/speed_command_mps", commanded)
        status = self.safety.supervisor
        logger.log_scalar("safety/l3/latched", float(status.latched))

    def waypoints(self, goal: Pose2D, avoid: tuple[str, ...]) -> list[tuple[float, float]]:
        """A clear path around the tables named in ``avoid`` (pelvis clearance 0.3 m)."""
        here = self.controller.base_state(self.data)
        footprints = []
        for name in avoid:
            t = getattr(self.layout, name)
            footprints.append(Footprint.rectangle(*t.center, t.length / 2.0, t.width / 2.0, t.yaw))
        return plan_path((here.x, here.y), (goal.x, goal.y), footprints, PathPlannerConfig(clearance=0.3))

    def run_leg(
        self, name: str, goal: Pose2D, avoid: tuple[str, ...], timeout_s: float, logger: RolloutLogger | None,
        renderer: CameraRenderer | None, stop_when_held_s: float | None = None,
    ) -> LegResult:  # fmt: skip
        """Follow a path around the ``avoid`` tables to ``goal``; with ``stop_when_held_s``, end once
        L1 has held the robot (commanded speed < HELD_SPEED_MPS because of α) that long."""
        follower = PathFollower(goal, self.waypoints(goal, avoid), FollowerConfig())
        start_time = self.data.time
        clearances: list[float] = []
        positions: list[tuple[float, float]] = []
        slowed = held_total = held = 0
        held_ticks = None if stop_when_held_s is None else round(stop_when_held_s * 50)
        while self.data.time - start_time < timeout_s and not follower.arrived:
            state = self.controller.base_state(self.data)
            positions.append((state.x, state.y))
            command = WholeBodyCommand(follower.command(state))
            self.surgeon.apply(self.data, self.script.pose_at(self.data.time))
            t = time.perf_counter()
            tick = self.safety.step(self.data, command)
            self.control_s += time.perf_counter() - t
            self.ticks += 1
            self.latched_ticks += tick.status.latched
            clearance = self.region.clearance((state.x, state.y))
            alpha = self.l1.regulate(ZERO_BASE, clearance).alpha
            nominal = math.hypot(command.base_velocity.vx, command.base_velocity.vy)
            commanded = tick.result.command.base.planar_speed
            self.last = (clearance, alpha, nominal, commanded)
            clearances.append(clearance)
            slowed += 0.0 < alpha < 1.0
            holding = alpha < 1.0 and commanded < HELD_SPEED_MPS
            held_total += holding
            held = held + 1 if holding else 0
            self.log(logger, renderer)
            if held_ticks is not None and held >= held_ticks:
                break
        state = self.controller.base_state(self.data)
        distance, _ = follower.errors(state)
        final = self.region.clearance((state.x, state.y))
        second_ago = (
            positions[-50] if len(positions) >= 50 else positions[0] if positions else (state.x, state.y)
        )
        return LegResult(
            name=name, goal=(goal.x, goal.y, goal.yaw), arrived=follower.arrived,
            duration_s=self.data.time - start_time, position_error_m=distance,
            min_clearance_m=min(clearances, default=final), final_clearance_m=final,
            slowed_ticks=slowed, held_ticks=held_total,
            last_second_motion_m=math.dist(second_ago, (state.x, state.y)),
        )  # fmt: skip


def run_approach_episode(
    cfg: ApproachEpisodeConfig, logger: RolloutLogger | None = None, render: bool = True
) -> ApproachReport:
    """Run the two legs; log to ``logger`` when given (cameras rendered unless ``render`` is False)."""
    from roboassist_vla.control import RobotFell

    wall = time.perf_counter()
    ep = _Episode(cfg)
    legs: list[LegResult] = []
    fell = False
    renderer = CameraRenderer(ep.model, cfg.render) if (logger is not None and render) else None
    try:
        every_table = ("sterile_table", "handover_table", "operating_table")
        legs.append(ep.run_leg("to the handover table", Pose2D(ep.handover.x, ep.handover.y, ep.handover.yaw),
                               every_table, cfg.walk_timeout_s, logger, renderer))  # fmt: skip
        here = ep.controller.base_state(ep.data)
        surgeon_xy = np.asarray(ep.surgeon.xy, float)
        goal_xy = _goal_inside(ep.region, np.array([here.x, here.y]), surgeon_xy, cfg.approach_depth_m)
        heading = math.atan2(surgeon_xy[1] - here.y, surgeon_xy[0] - here.x)
        # The operating table is not avoided: the goal is inside Ω_op on purpose, and only L1 stands
        # between the robot and the surgeon.
        legs.append(ep.run_leg("toward the surgeon (goal inside Ω_op)", Pose2D(*goal_xy, heading),
                               ("sterile_table", "handover_table"), cfg.approach_timeout_s, logger, renderer,
                               stop_when_held_s=1.0))  # fmt: skip
    except RobotFell as err:
        fell = True
        if logger is not None:
            logger.log_event("events", f"robot fell: {err}", level="ERROR")
    finally:
        if renderer is not None:
            renderer.close()
    return ApproachReport(
        legs=legs, sim_time_s=ep.data.time, wall_time_s=time.perf_counter() - wall,
        control_ms_per_tick=1e3 * ep.control_s / max(ep.ticks, 1),
        render_ms_per_frame=1e3 * ep.render_s / max(ep.frames * len(cfg.cameras), 1),
        frames_logged=ep.frames, fell=fell, l3_latched_ticks=ep.latched_ticks,
    )  # fmt: skip


def report_markdown(
    report: ApproachReport, cfg: ApproachEpisodeConfig, extra: dict[str, Any] | None = None
) -> str:
    """A short human-readable report of one approach episode."""
    header = ("leg", "arrived", "time (s)", "goal error (m)", "min d (m)", "final d (m)",
              "slowed by L1 (ticks)", "held by L1 (ticks)", "moved in last 1 s (m)")  # fmt: skip
    l1 = cfg.l1
    lines = [
        "# RoboAssist demo: approach episode",
        "",
        f"seed {cfg.seed}; L1 α family `{l1.scaling}` (d_stop {l1.d_stop_m} m, d_slow {l1.d_slow_m} m)",
        "",
        "| " + " | ".join(header) + " |",
        "|" + "---|" * len(header),
    ]
    for leg in report.legs:
        cells = (
            leg.name, "yes" if leg.arrived else "no", f"{leg.duration_s:.1f}", f"{leg.position_error_m:.3f}",
            f"{leg.min_clearance_m:.3f}", f"{leg.final_clearance_m:.3f}", str(leg.slowed_ticks),
            str(leg.held_ticks), f"{leg.last_second_motion_m:.3f}",
        )  # fmt: skip
        lines.append("| " + " | ".join(cells) + " |")
    approach = report.legs[-1] if len(report.legs) == 2 else None
    verdict = (
        "L1 held the robot outside Ω_op (final d > 0) although the goal lay inside it."
        if approach is not None and approach.final_clearance_m > 0.0 and not approach.arrived
        else "L1 did NOT hold the robot outside Ω_op: see the table."
    )
    lines += [
        "", f"- {verdict}",
        f"- robot fell: {'yes' if report.fell else 'no'}",
        f"- L3 runtime supervisor (e^F, e^V, e^O over {report.sim_time_s / 0.02:.0f} ticks): latched in "
        f"{report.l3_latched_ticks} ticks{' (a fault stopped the robot)' if report.l3_latched_ticks else ''}",
        f"- simulated {report.sim_time_s:.1f} s in {report.wall_time_s:.1f} s wall "
        f"({report.real_time_factor:.2f}x real time, including rendering)",
        f"- control tick (policy + PD + physics): {report.control_ms_per_tick:.2f} ms; "
        f"render: {report.render_ms_per_frame:.1f} ms per camera frame; {report.frames_logged} frames logged",
    ]  # fmt: skip
    for key, value in (extra or {}).items():
        lines.append(f"- {key}: {value}")
    lines += report.notes
    return "\n".join(lines) + "\n"
