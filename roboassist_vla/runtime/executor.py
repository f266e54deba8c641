"""The skill executor: runs the agent's tasks as skills on the workflow env, one at a time.

``dispatch(task)`` checks the task's precondition p_j against the state perceived now and starts
its skill (:mod:`roboassist_vla.runtime.skills`); each control period :meth:`SkillExecutor.action`
ticks it (or holds the robot when idle); a finished skill's effect e_j is verified against the state
perceived after it (every atom it adds holds, every atom it deletes is gone) and reported to the
agent as :class:`~roboassist_vla.planner.observations.TaskFeedback` with that state. ``interrupt``
stops the running skill where it is (the robot holds) and reports ``canceled`` with the state it
left. A latched L3 supervisor fails the running skill (``safety``); the robot then holds.

The hold action (arms and hands at the last commanded targets, base velocity zero) is what the
robot does between skills: a held object stays in the hand while the agent decides.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from roboassist_vla.planner.observations import TaskFeedback
from roboassist_vla.planner.robot_task import RobotTask, TaskStatus
from roboassist_vla.planner.world_state import Literal, WorldState
from roboassist_vla.runtime.skill import Skill, SkillStatus
from roboassist_vla.runtime.skills.context import SkillContext, ready_action
from roboassist_vla.runtime.skills.library import build_skill


@dataclass(frozen=True)
class SkillRecord:
    """One skill execution for the timeline: task, skill, start/end (s, sim), outcome, why."""

    task_id: str
    skill: str
    params: dict[str, Any]
    start: float
    end: float
    status: str
    detail: str


def effect_mismatch(task: RobotTask, world: WorldState) -> str:
    """Which of ``task``'s expected effects do not hold in ``world`` ('' when all do)."""
    wrong = [str(Literal(a)) for a in task.effect.add if a not in world.atoms]
    wrong += [str(Literal(a, False)) for a in task.effect.delete if a in world.atoms]
    return ", ".join(sorted(wrong))


class SkillExecutor:
    """See the module docstring. ``perceive()`` returns the current s_t; ``latched()`` the L3 latch."""

    def __init__(self, ctx: SkillContext, perceive: Any, latched: Any) -> None:
        self.ctx = ctx
        self._perceive = perceive
        self._latched = latched
        self.hold = ready_action(ctx.env)
        self.task: RobotTask | None = None
        self.skill: Skill | None = None
        self.started = 0.0
        self.feedback: list[TaskFeedback] = []
        self.timeline: list[SkillRecord] = []

    @property
    def idle(self) -> bool:
        return self.task is None

    def current_hold(self) -> np.ndarray:
        return self.hold

    # ------------------------------------------------------------------------------- commands
    def dispatch(self, task: RobotTask, obs: dict[str, Any], info: dict[str, Any]) -> None:
        now = self.ctx.env.time
        if self.task is not None:
            self._report(task, TaskStatus.FAILED, f"executor busy with {self.task.task_id}", now, now)
            return
        world = self._perceive()
        unmet = world.unmet(task.precondition)
        if unmet:
            detail = "precondition unmet: " + ", ".join(str(lit) for lit in unmet)
            self._report(task, TaskStatus.FAILED, detail, now, now, world)
            return
        skill = build_skill(task.skill, self.ctx, self.current_hold)
        try:
            skill.start(task.params_dict, obs, info)
        except Exception as err:  # a skill that cannot start fails; the run goes on
            self._report(
                task, TaskStatus.FAILED, f"start failed: {type(err).__name__}: {err}", now, now, world
            )
            return
        self.task, self.skill, self.started = task, skill, now

    def interrupt(self, task_id: str, reason: str) -> None:
        if self.task is None or self.task.task_id != task_id or self.skill is None:
            return
        self.skill.interrupt()
        self._finish(TaskStatus.CANCELED, f"interrupted: {reason}")

    # ---------------------------------------------------------------------------------- tick
    def action(self, obs: dict[str, Any], info: dict[str, Any]) -> np.ndarray:
        """This control period's action: the running skill's, else the hold."""
        if self.skill is None:
            return self._still(self.hold)
        if self._latched():
            self._finish(TaskStatus.FAILED, "safety: L3 latched; the supervisor holds the robot")
            return self._still(self.hold)
        tick = self.skill.tick(obs, info)
        if tick.status is SkillStatus.RUNNING:
            assert tick.action is not None
            self.hold = self._still(tick.action)
            return tick.action
        if tick.status is SkillStatus.FAILED:
            self._finish(TaskStatus.FAILED, tick.detail)
        else:
            self._verify(tick.detail)
        return self._still(self.hold)

    def _verify(self, detail: str) -> None:
        assert self.task is not None
        world = self._perceive()
        wrong = effect_mismatch(self.task, world)
        if wrong:
            self._finish(TaskStatus.FAILED, f"effect not observed: {wrong} ({detail})", world)
        else:
            self._finish(TaskStatus.COMPLETED, detail, world)

    def _finish(self, status: TaskStatus, detail: str, world: WorldState | None = None) -> None:
        assert self.task is not None
        self._report(self.task, status, detail, self.started, self.ctx.env.time, world)
        self.task, self.skill = None, None

    def _report(
        self, task: RobotTask, status: TaskStatus, detail: str, start: float, end: float,
        world: WorldState | None = None,
    ) -> None:  # fmt: skip
        world = world if world is not None else self._perceive()
        self.feedback.append(TaskFeedback(task.task_id, status, world, detail))
        self.timeline.append(
            SkillRecord(task.task_id, task.skill, task.params_dict, start, end, status.value, detail)
        )

    def take_feedback(self) -> tuple[TaskFeedback, ...]:
        out, self.feedback = tuple(self.feedback), []
        return out

    @staticmethod
    def _still(action: np.ndarray) -> np.ndarray:
        out = np.array(action, dtype=np.float64, copy=True)
        out[-3:] = 0.0
        return out
