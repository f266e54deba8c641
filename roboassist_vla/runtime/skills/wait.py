"""``wait(seconds)``: hold still (arms at the hold targets, base velocity zero) for a simulated time."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from roboassist_vla.planner.robot_task import ParamValue
from roboassist_vla.runtime.skill import Skill, SkillTick
from roboassist_vla.runtime.skills.context import SkillContext


class WaitSkill(Skill):
    name = "wait"

    def __init__(self, ctx: SkillContext, hold: Callable[[], np.ndarray]) -> None:
        self.ctx = ctx
        self._hold = hold
        self.until = 0.0

    def start(self, params: Mapping[str, ParamValue], obs: dict[str, Any], info: dict[str, Any]) -> None:
        self.until = self.ctx.env.time + float(params["seconds"])

    def tick(self, obs: dict[str, Any], info: dict[str, Any]) -> SkillTick:
        if self.ctx.env.time >= self.until:
            return SkillTick.succeeded()
        return SkillTick.running(self._hold())
