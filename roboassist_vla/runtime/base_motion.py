"""Driving the base of the workflow env one control period at a time (world frame, m, rad).

:class:`BaseDrive` steps a :class:`~roboassist_vla.control.PathFollower` once per control period and
returns its nominal velocity command, which goes into the env action and from there through L1
(the walking controller's arbitrated base command; the kinematic base integrates it). The follower's
settle count is in control periods here (30 Hz), not in 50 Hz policy ticks.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from roboassist_vla.control import BaseState, NavigationConfig, PathFollower, Pose2D, VelocityCommand
from roboassist_vla.envs.workflow import WorkflowEnv

# Arrival at a table's approach pose (navigation) and at a work station (the few-cm step in before an
# arm skill: the grasp spot is at the edge of the right arm's reach, and 1-2 cm further back the side
# wrap knocks the bottle over). The follower stops
# each axis inside half the tolerance and holds inside ``stop_band`` of it: a band >= 1/sqrt(2) holds
# wherever both axes have stopped (with 0.5, a kinematic base stopping at 1.3 cm on both axes waits
# forever at 1.8 cm).
# Every navigation goal is followed by a skill's own step to its work station, so the arrival is loose:
# inside 5 cm the walking base kept stepping about the goal until the time limit. Inside 10 cm it still
# did at the operating table (bench/carry.py, gauze seeds 0-9: 3 of 9 carries "not reached in 70 s",
# 0.11-0.13 m off): each time the command stops, the walking base drifts 5-10 cm sideways within ~1 s
# (traced), so it never stood 1 s (30 control periods) inside the band; 15 cm and 0.5 s hold it.
NAVIGATION = NavigationConfig(settle_ticks=15, stop_band=0.75, position_tolerance=0.15,
                              heading_tolerance=math.radians(8.0))  # fmt: skip
WORK_STATION = NavigationConfig(
    settle_ticks=10, position_tolerance=0.012, heading_tolerance=math.radians(2.0), max_speed=0.3,
    stop_band=0.75,
)  # fmt: skip
# The walking base cannot stop inside 1.2 cm: each corrective step moves it 3-5 cm and it coasts on
# after the command stops, so with that tolerance it steps back and forth about the station until the
# time limit. It stops inside 1 cm and holds while within 2 cm. The speed floor: on the default
# 0.05 m/s the policy shifts its weight without stepping (as at the handover station); deployment
# seeds 100-105 (bench/deploy.py): gauze stations not reached 13/18 -> 3/18, instrument 1/6 -> 2/6.
WALKING_WORK_STATION = replace(WORK_STATION, position_tolerance=0.02, heading_tolerance=math.radians(3.0),
                               stop_band=0.5, min_speed=0.12)  # fmt: skip
# The handover's station: its expert aims at the surgeon's live palm from wherever the base stands, and
# the step in from the staging pose is slowed most by L1 (α ≈ 0.45 at the station): the policy does
# not walk on the ~0.04 m/s that a floor of 0.05-0.08 m/s leaves after L1's scaling (the base stood
# 8-10 cm short, shifting its weight, for 25 s); a floor of 0.15 m/s leaves ~0.07 m/s.
# It holds inside 3/4 of its 5 cm (the grasp stations' half): 3-4 cm off sideways, the floor's lateral
# step scaled by L1 (0.15 x α 0.45) did not move the base, which stepped in place for the station's
# whole time limit (deployment seed 0, the instrument's handover: 25 s at 3.0-3.9 cm).
HANDOVER_STATION = replace(WALKING_WORK_STATION, position_tolerance=0.05, heading_tolerance=math.radians(5.0),
                           min_speed=0.15, stop_band=0.75)  # fmt: skip
# Stepping back out from the handover station to the staging pose, 0.6 m behind it: holonomic the whole
# way (backwards, no turn toward the goal), arrival as loose as navigation's.
LEAVE_STATION = replace(HANDOVER_STATION, approach_radius=1.0, position_tolerance=0.08,
                        heading_tolerance=math.radians(10.0))  # fmt: skip


def base_state(env: WorkflowEnv) -> BaseState:
    """The pelvis' planar state (the walking controller's estimate, or the kinematic base's pose)."""
    controller = env.controller
    if env.base == "walking":
        return controller.base_state(env.data)  # type: ignore[union-attr]
    x, y, yaw = env.base_pose()
    return BaseState(float(x), float(y), float(yaw), 0.0, 0.0, 0.0, env.time)


def stance_state(samples: Sequence[BaseState]) -> BaseState:
    """Where a walking base stands: the mean planar pose of ``samples`` (about a gait cycle of
    ticks). Its pelvis sways 3-7 cm to either side with every step, also while it steps in place
    (traced at the grasp stations), so one instant's pose says more about the step than the stance."""
    if not samples:
        raise ValueError("stance_state needs at least one sample")
    yaw = math.atan2(sum(math.sin(s.yaw) for s in samples), sum(math.cos(s.yaw) for s in samples))
    n = len(samples)
    x, y = sum(s.x for s in samples) / n, sum(s.y for s in samples) / n
    return BaseState(x, y, yaw, 0.0, 0.0, 0.0, samples[-1].time)


def pose_of(env: WorkflowEnv) -> Pose2D:
    s = base_state(env)
    return Pose2D(s.x, s.y, s.yaw)


# Acceleration limits of the commanded base velocity (m/s², rad/s²): a step change of the command is
# a jolt to an object held in the hand (a kinematic base follows it at once, dropping the object).
MAX_ACCEL = 0.6
MAX_YAW_ACCEL = 1.5
# Walking with an object in the hand: slower, gentler turns (the held object's inertia pulls on the
# fingers' squeeze at every start, stop and turn of the base; the corrective in-place steps of a 5 cm
# arrival shook a bottle out of the hand after a 55 s carry).
# Turning at 0.5 rad/s (was 0.3; the bottle's limit above): the carry's two turns on the spot, ~1.5 rad
# leaving the sterile table and ~2.2 rad at the staging pose, took 12 of its 34 s (bench/carry.py,
# gauze seeds 0-9: 34.0 -> 30.5 s per carry, held 9/9 -> 8/9, the one lost at the staging pose on the
# seed that also lost it at 0.3 rad/s before the 15 cm arrival).
# Walking at 0.45 m/s, accelerating at 0.45 m/s² (was 0.3 and 0.3) once the instrument's stiff contact
# (sim/scene/objects.py) kept it in the pinch: bench/carry.py, row [instrument, gauze], seeds 0-9,
# navigate 29.2 -> 23.8 s (instrument) and 30.5 -> 23.6 s (gauze), held 9/10 and 8/9 at both speeds
# (the same seeds lost: instrument 9 early in the walk, gauze 7 at the staging pose).
CARRYING = replace(NAVIGATION, max_speed=0.45, max_lateral_speed=0.15, max_yaw_rate=0.5)
CARRY_ACCEL = 0.45
CARRY_YAW_ACCEL = 1.0


class BaseDrive:
    """Follow ``waypoints`` to ``goal`` within ``timeout_s`` (simulated seconds from the first step),
    the command rate-limited by ``accel`` (m/s²) and ``yaw_accel`` (rad/s²)."""

    def __init__(
        self,
        goal: Pose2D,
        waypoints: list[tuple[float, float]],
        cfg: NavigationConfig = NAVIGATION,
        timeout_s: float = 40.0,
        accel: float = MAX_ACCEL,
        yaw_accel: float = MAX_YAW_ACCEL,
    ) -> None:
        self.follower = PathFollower(goal, waypoints, replace(cfg))
        self.timeout_s = timeout_s
        self.accel, self.yaw_accel = accel, yaw_accel
        self.started: float | None = None
        self._last = VelocityCommand(0.0, 0.0, 0.0)

    @property
    def arrived(self) -> bool:
        return self.follower.arrived

    def timed_out(self, now: float) -> bool:
        return self.started is not None and now - self.started > self.timeout_s

    def command(self, env: WorkflowEnv) -> VelocityCommand:
        if self.started is None:
            self.started = env.time
        v = self.follower.command(base_state(env))
        dv, dw = self.accel * env.control_dt, self.yaw_accel * env.control_dt
        last = self._last
        self._last = VelocityCommand(
            last.vx + float(np.clip(v.vx - last.vx, -dv, dv)),
            last.vy + float(np.clip(v.vy - last.vy, -dv, dv)),
            last.yaw_rate + float(np.clip(v.yaw_rate - last.yaw_rate, -dw, dw)),
        )
        return self._last

    def errors(self, env: WorkflowEnv, state: BaseState | None = None) -> tuple[float, float]:
        """Distance (m) and heading error (rad) to the goal from ``state`` (default: the base now)."""
        return self.follower.errors(base_state(env) if state is None else state)

    def within_tolerance(
        self, env: WorkflowEnv, position_m: float | None = None, state: BaseState | None = None
    ) -> bool:
        """Inside the follower's arrival tolerances now, or at ``state`` (a walking base at a goal keeps
        shifting its weight in and out of the tighter hold band); ``position_m`` replaces the position
        tolerance."""
        distance, heading = self.errors(env, state)
        cfg = self.follower.cfg
        limit = cfg.position_tolerance if position_m is None else position_m
        return distance < limit and abs(heading) < cfg.heading_tolerance


def with_base(action: np.ndarray, v: VelocityCommand) -> np.ndarray:
    """``action`` (the workflow env's layout) with its base velocity replaced by ``v``."""
    out = np.array(action, dtype=np.float64, copy=True)
    out[-3:] = (v.vx, v.vy, v.yaw_rate)
    return out
