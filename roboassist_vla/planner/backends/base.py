"""The planner-backend interface: a plan request in, a validated task sequence out.

A request carries what the method decided to regenerate: the state the new tasks start from
(for residual replanning, the expected state after the retained prefix), the requirements to
serve in order, the retained unfinished tasks (context only: the prompt references them by id, their
expected effects are already in the start state), the tasks kept after the window (the plan must
rejoin them), the gating nodes and recent history.
A backend returns tasks as (skill, params, requirement, role); the replanner instantiates them
through the skill library, so p_j and e_j always come from K, never from the backend.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

from roboassist_vla.planner.backends.tokens import TokenUsage
from roboassist_vla.planner.human_track import HumanTrack
from roboassist_vla.planner.memory import Requirement
from roboassist_vla.planner.robot_task import ParamValue, RobotTask, TaskRole
from roboassist_vla.planner.skills import SkillLibrary
from roboassist_vla.planner.world_state import WorldState


@dataclass(frozen=True, slots=True)
class PlanRequest:
    method: str
    trigger: str
    start_state: WorldState
    requirements: tuple[Requirement, ...]
    retained: tuple[RobotTask, ...]
    track: HumanTrack
    history: tuple[str, ...]
    skills: SkillLibrary
    #: Free-form context representation (the flat context of the Reactive agent).
    flat_status: tuple[tuple[str, bool], ...] | None = None
    #: An earlier planning call of this session sent the same static system prompt, so a
    #: prefix-caching server holds it (deterministic runs count it as cached input).
    prefix_cached: bool = False
    #: Pending tasks kept after the window (residual replanning's rejoin point): the plan must
    #: leave a state in which they run unchanged. Empty ⇒ the plan runs to the end of the queue.
    kept_after: tuple[RobotTask, ...] = ()


@dataclass(frozen=True, slots=True)
class PlannedTask:
    skill: str
    params: tuple[tuple[str, ParamValue], ...]
    requirement_id: str | None
    role: TaskRole

    def to_json(self) -> dict[str, object]:
        return {
            "skill": self.skill,
            "params": dict(self.params),
            "requirement": self.requirement_id,
            "role": self.role.value,
        }


@dataclass(frozen=True, slots=True)
class PlanResult:
    """Validated tasks; ``blocked`` names the first requirement that could not be planned."""

    tasks: tuple[PlannedTask, ...]
    usage: TokenUsage | None = None
    blocked: str | None = None
    attempts: int = 1


class PlannerBackend(Protocol):
    name: str

    def plan(self, request: PlanRequest) -> PlanResult:
        """Tasks serving ``request.requirements`` in order from ``request.start_state``."""
        ...

    def account(self, request: PlanRequest, result: PlanResult) -> TokenUsage:
        """Input + output tokens of this call (the server's count, or what it would have been)."""
        ...
