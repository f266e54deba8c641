"""The agent's complete state: C_t = ⟨s_t, Z_t, K, M_t, H_t⟩ minus the static parts.

K (skill library), workflow knowledge, the backend and the configuration are static and live in
:class:`~roboassist_vla.planner.agent_step.RoboAssistAgent`; everything that changes is in this
frozen value, so a decision cycle is a pure function of (state, observations) and a run can be
replayed from its observation log.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

from roboassist_vla.planner.gating import GatingMap
from roboassist_vla.planner.history import HistoryRecord, PlanningCall, failures
from roboassist_vla.planner.human_track import HumanTrack
from roboassist_vla.planner.memory import TaskMemory
from roboassist_vla.planner.robot_task import RobotTask, TaskStatus
from roboassist_vla.planner.world_state import WorldState


class ReplanPolicy(StrEnum):
    """Where regeneration starts: at k* (RoboAssist) or at the first pending task (FullReplan)."""

    RESIDUAL = "residual"
    FULL = "full"


@dataclass(frozen=True)
class AgentConfig:
    """Task-level agent options (draccus-compatible; ``--planner.anticipation_stages=2`` …).

    ``anticipation_stages`` is the anticipation horizon: how many stages beyond the observed one
    the agent anticipates needs for from workflow knowledge (plus one while the current stage is
    predicted complete, see :func:`~roboassist_vla.planner.anticipation.horizon`). ``None`` — the
    default — anticipates every remaining stage, so R holds the whole remaining procedure. That
    follows the paper, which bounds prediction nowhere: the agent "estimates procedural progress and
    predicts subsequent actions from observations, workflow knowledge, and interaction history" and
    "generates R_t from confirmed requirements and anticipated assistance needs" (section
    "Interactive planning and online process alignment"); a task change "may invalidate the
    remaining plan", and each request-order trial "changes the required delivery order", i.e. it
    re-orders deliveries already queued. Every planning method (RoboAssist, FullReplan, Reactive)
    reads the same value; the Scripted FSM follows its fixed script.
    """

    replanning: ReplanPolicy = ReplanPolicy.RESIDUAL
    #: Stages beyond the observed one whose needs are anticipated (``None`` ⇒ the whole procedure).
    anticipation_stages: int | None = None
    #: Failed skill executions tolerated per requirement before the agent gives up.
    max_failures_per_requirement: int = 2
    #: History records included in a planning prompt.
    history_window: int = 6

    def __post_init__(self) -> None:
        object.__setattr__(self, "replanning", ReplanPolicy(self.replanning))
        if self.anticipation_stages is not None and self.anticipation_stages < 0:
            raise ValueError(f"anticipation_stages={self.anticipation_stages} must be ≥ 0 or None")
        if self.max_failures_per_requirement < 0:
            raise ValueError(f"max_failures_per_requirement={self.max_failures_per_requirement} must be ≥ 0")


@dataclass(frozen=True, slots=True)
class AgentState:
    time: float
    world: WorldState
    track: HumanTrack
    tasks: tuple[RobotTask, ...]
    phi: GatingMap
    memory: TaskMemory
    history: tuple[HistoryRecord, ...] = ()
    task_seq: int = 0
    #: Task whose interruption was requested; replanning waits for the executor's report.
    interrupting: str | None = None
    #: Set when the agent gave up (retry limit, planner failure); no further dispatch.
    aborted: str | None = None
    #: Requirement that could not be planned, and the world it was tried in.
    blocked: tuple[str, WorldState] | None = None

    @property
    def z(self) -> tuple[HumanTrack, tuple[RobotTask, ...], GatingMap]:
        """Z_t = (U_t, R_t, φ_t)."""
        return self.track, self.tasks, self.phi

    @property
    def executing(self) -> RobotTask | None:
        return next((t for t in self.tasks if t.status is TaskStatus.EXECUTING), None)

    def index_of(self, task_id: str) -> int | None:
        return next((j for j, t in enumerate(self.tasks) if t.task_id == task_id), None)

    @property
    def planning_calls(self) -> tuple[PlanningCall, ...]:
        return tuple(h for h in self.history if isinstance(h, PlanningCall))

    def failures(self, requirement_id: str) -> int:
        return failures(self.history, requirement_id)
