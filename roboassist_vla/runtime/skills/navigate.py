"""``navigate(target)`` and ``retreat()``: walk the base to a table's approach pose or to standby.

At the operating table the goal is the handover staging pose
(:func:`~roboassist_vla.runtime.work_stations.handover_staging`: behind the handover station, facing
the surgeon), since the robot's one job there is a handover.

The route goes around the table tops and Ω_op (:mod:`roboassist_vla.runtime.table_navigation`); the
follower's nominal command goes into the action's base velocity, so every base command passes L1
(the arbiter's α(d) on the walking base). The arms and hands keep the executor's hold targets, so a
held object is carried (in the grasp's carry posture, :mod:`.carry`), and while one is carried the
base walks with the carrying speed and acceleration limits
(:data:`~roboassist_vla.runtime.base_motion.CARRYING`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from roboassist_vla.control import Pose2D
from roboassist_vla.planner.robot_task import ParamValue
from roboassist_vla.planner.vocabulary import OPERATING_TABLE, STANDBY
from roboassist_vla.runtime.base_motion import (
    CARRY_ACCEL,
    CARRY_YAW_ACCEL,
    CARRYING,
    NAVIGATION,
    BaseDrive,
    pose_of,
    with_base,
)
from roboassist_vla.runtime.skill import Skill, SkillTick
from roboassist_vla.runtime.skills.context import SkillContext
from roboassist_vla.runtime.table_navigation import route_to, table_route
from roboassist_vla.runtime.work_stations import handover_staging


class NavigateSkill(Skill):
    """Walk to ``params["target"]`` (a table, or ``standby``); ``retreat`` is the standby case."""

    name = "navigate"

    def __init__(self, ctx: SkillContext, hold: Callable[[], np.ndarray], retreat: bool = False) -> None:
        self.ctx = ctx
        self._hold = hold  # the executor's current hold action
        self.retreat = retreat
        self.drive: BaseDrive | None = None
        self.target = ""

    def start(self, params: Mapping[str, ParamValue], obs: dict[str, Any], info: dict[str, Any]) -> None:
        env = self.ctx.env
        self.target = STANDBY if self.retreat else str(params["target"])
        here = pose_of(env)
        if self.target == STANDBY:
            goal, waypoints = route_to(here, self.ctx.standby, self.ctx.tables(), env.omega)
        elif self.target == OPERATING_TABLE:
            staging = handover_staging(env.surgeon)
            goal, waypoints = route_to(
                here, Pose2D(staging.x, staging.y, staging.yaw), self.ctx.tables(), env.omega
            )
        else:
            goal, waypoints = table_route(here, self.ctx.tables(), self.target, env.omega)
        if self.ctx.carrying is None:
            self.drive = BaseDrive(goal, waypoints, NAVIGATION, self.ctx.limits.navigate_s)
        else:
            self.drive = BaseDrive(goal, waypoints, CARRYING, self.ctx.limits.carry_navigate_s, CARRY_ACCEL,
                                   CARRY_YAW_ACCEL)  # fmt: skip

    def tick(self, obs: dict[str, Any], info: dict[str, Any]) -> SkillTick:
        drive, env = self.drive, self.ctx.env
        assert drive is not None, "start() first"
        if drive.arrived:
            return SkillTick.succeeded(f"at {self.target}")
        if drive.timed_out(env.time):
            distance, heading = drive.errors(env)
            return SkillTick.failed(f"{self.target} not reached in {drive.timeout_s:.0f} s: "
                                    f"{distance:.2f} m, {heading:.2f} rad off")  # fmt: skip
        return SkillTick.running(with_base(self._hold(), drive.command(env)))
