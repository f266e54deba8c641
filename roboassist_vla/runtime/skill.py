"""The one interface every skill of the deployment runtime implements.

A skill is started with its parameters θ_j (the planner's task params), then ticked once per control
period of the :class:`~roboassist_vla.envs.workflow.WorkflowEnv` until it reports ``SUCCEEDED`` or
``FAILED``; :meth:`Skill.interrupt` stops it where it is (the arms hold, the base stands still) and the
executor then reports the physical state the skill left behind. A tick returns the env action the
skill wants next (the workflow env's full layout: both arms and hands, then the base velocity), which
the executor sends through the safety layers; a skill never steps the env itself.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass
from enum import StrEnum
from typing import Any

import numpy as np

from roboassist_vla.planner.robot_task import ParamValue


class SkillStatus(StrEnum):
    RUNNING = "running"
    SUCCEEDED = "succeeded"
    FAILED = "failed"


@dataclass(frozen=True)
class SkillTick:
    """One tick's outcome: the status, the action to send while running (``None`` once finished) and,
    when finished, why (``detail``)."""

    status: SkillStatus
    action: np.ndarray | None = None
    detail: str = ""

    @classmethod
    def running(cls, action: np.ndarray) -> SkillTick:
        return cls(SkillStatus.RUNNING, action)

    @classmethod
    def succeeded(cls, detail: str = "") -> SkillTick:
        return cls(SkillStatus.SUCCEEDED, None, detail)

    @classmethod
    def failed(cls, detail: str) -> SkillTick:
        return cls(SkillStatus.FAILED, None, detail)


class Skill(ABC):
    """Base class: :meth:`start`, then :meth:`tick` until finished; :meth:`interrupt` at any time.

    ``obs`` and ``info`` are the env's last observation and info (privileged state included).
    """

    name: str = "skill"

    @abstractmethod
    def start(self, params: Mapping[str, ParamValue], obs: dict[str, Any], info: dict[str, Any]) -> None:
        """Begin with parameters ``params`` (validated by the planner's skill library)."""

    @abstractmethod
    def tick(self, obs: dict[str, Any], info: dict[str, Any]) -> SkillTick:
        """The next action, or the outcome."""

    def interrupt(self) -> None:  # noqa: B027 - most skills need nothing beyond the executor's hold
        """Stop now; the executor holds the robot where it is from the next tick on."""
