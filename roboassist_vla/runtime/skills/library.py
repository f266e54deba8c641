"""Skill name (the planner's skill library K) -> a fresh :class:`~roboassist_vla.runtime.skill.Skill`."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from roboassist_vla.planner.exceptions import UnknownSkill
from roboassist_vla.planner.skills import default_skill_library
from roboassist_vla.runtime.skill import Skill
from roboassist_vla.runtime.skills.context import SkillContext
from roboassist_vla.runtime.skills.manipulate import ManipulationSkill
from roboassist_vla.runtime.skills.navigate import NavigateSkill
from roboassist_vla.runtime.skills.wait import WaitSkill

GRASP_PREFIX = "grasp_"


def build_skill(name: str, ctx: SkillContext, hold: Callable[[], np.ndarray]) -> Skill:
    """The skill that executes the planner skill ``name``; ``hold`` gives the executor's hold action."""
    if name == "navigate":
        return NavigateSkill(ctx, hold)
    if name == "retreat":
        return NavigateSkill(ctx, hold, retreat=True)
    if name == "wait":
        return WaitSkill(ctx, hold)
    if name in ("place", "handover"):
        return ManipulationSkill(ctx, hold, name)
    if name.startswith(GRASP_PREFIX):
        return ManipulationSkill(ctx, hold, "grasp", name[len(GRASP_PREFIX) :])
    raise UnknownSkill(name, default_skill_library().names)
