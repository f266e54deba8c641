"""What the runtime hands the agent each decision cycle, and the commands it gets back."""

from __future__ import annotations

from dataclasses import dataclass

from roboassist_vla.planner.evidence import EvidenceEvent
from roboassist_vla.planner.memory import RequestUpdate
from roboassist_vla.planner.robot_task import RobotTask, TaskStatus
from roboassist_vla.planner.world_state import WorldState


@dataclass(frozen=True, slots=True)
class TaskFeedback:
    """The executor's report on a task: how it ended and the physical state it left behind."""

    task_id: str
    status: TaskStatus
    world: WorldState | None = None
    detail: str = ""


@dataclass(frozen=True, slots=True)
class Observations:
    """One decision cycle's input: evidence, instruction updates, executor feedback, perception."""

    time: float
    evidence: tuple[EvidenceEvent, ...] = ()
    updates: tuple[RequestUpdate, ...] = ()
    feedback: tuple[TaskFeedback, ...] = ()
    #: Perceived scene and robot state (inventory, possession, base pose, slot occupancy).
    world: WorldState | None = None
    executor_idle: bool = True
    #: Runtime supervision (L3 latch released, no safety stop) permits motion.
    motion_permitted: bool = True


@dataclass(frozen=True, slots=True)
class Dispatch:
    task: RobotTask


@dataclass(frozen=True, slots=True)
class Interrupt:
    task_id: str
    reason: str


ExecutorCommand = Dispatch | Interrupt
