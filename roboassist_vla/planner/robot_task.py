"""Robot task node v_j = (k_j, θ_j, σ_j, p_j, e_j) and its status life cycle.

``precondition`` p_j is physical only (object availability and possession, robot configuration,
resource occupancy); human-process readiness never appears in it and lives in the gating map φ.
``requirement_id`` and ``role`` record which assistance requirement the task serves and whether it
is the delivery itself, so the divergence point can tell when a requirement was invalidated.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from enum import StrEnum

from roboassist_vla.planner.exceptions import InvalidTransition
from roboassist_vla.planner.world_state import Effect, Literal

ParamValue = str | float


class TaskStatus(StrEnum):
    """σ_j ∈ {pending, executing, completed, failed, canceled}."""

    PENDING = "pending"
    EXECUTING = "executing"
    COMPLETED = "completed"
    FAILED = "failed"
    CANCELED = "canceled"

    @property
    def unfinished(self) -> bool:
        return self in (TaskStatus.PENDING, TaskStatus.EXECUTING)


_ALLOWED: dict[TaskStatus, frozenset[TaskStatus]] = {
    TaskStatus.PENDING: frozenset({TaskStatus.EXECUTING, TaskStatus.CANCELED}),
    TaskStatus.EXECUTING: frozenset({TaskStatus.COMPLETED, TaskStatus.FAILED, TaskStatus.CANCELED}),
    TaskStatus.COMPLETED: frozenset(),
    TaskStatus.FAILED: frozenset(),
    TaskStatus.CANCELED: frozenset(),
}


class TaskRole(StrEnum):
    """Why a task exists: preparation for a requirement, the delivery itself, or clearing a hand."""

    PREPARE = "prepare"
    DELIVER = "deliver"
    STOW = "stow"


@dataclass(frozen=True, slots=True)
class RobotTask:
    task_id: str
    skill: str
    params: tuple[tuple[str, ParamValue], ...]
    status: TaskStatus
    precondition: tuple[Literal, ...]
    effect: Effect
    requirement_id: str | None = None
    role: TaskRole = TaskRole.PREPARE
    #: Fingerprint of the requirement (object, mode, gates) when the task was generated.
    requirement_key: tuple[str, ...] = ()

    def param(self, name: str) -> ParamValue:
        return dict(self.params)[name]

    @property
    def params_dict(self) -> dict[str, ParamValue]:
        return dict(self.params)

    def with_status(self, status: TaskStatus) -> RobotTask:
        """The same task with σ changed, if the life cycle allows the change."""
        if status not in _ALLOWED[self.status]:
            raise InvalidTransition(self.task_id, self.status.value, status.value)
        return replace(self, status=status)

    def to_json(self) -> dict[str, object]:
        return {
            "id": self.task_id,
            "skill": self.skill,
            "params": self.params_dict,
            "requirement": self.requirement_id,
            "role": self.role.value,
            "status": self.status.value,
        }
