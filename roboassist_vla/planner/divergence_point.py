"""The divergence point k*.

k* is the earliest unfinished task v_j (index into R_t) such that

1. its requirement is invalidated: the requirement was canceled or delivered, its content
   (object, mode, gates) changed, or its delivery position no longer matches the required order —
   the requirements planned to be delivered before it differ from those required before it;
2. its human-process dependency is invalidated: a node of φ(j) was revoked by contradictory
   evidence after the gate was created; or
3. its physical precondition can no longer be established by the retained prefix: progressing
   the revalidated state s_t through the expected effects of the unfinished tasks before it,
   p_j does not hold. (A future precondition that an earlier task establishes is therefore
   *not* a divergence: the progression makes it true before v_j is reached.)

For a precondition divergence at v_j, k* moves back over the pending tasks of the same requirement
that directly precede v_j (never past an executing or finished task): that sub-plan was generated
as a unit to establish v_j's precondition chain (walk to the object's site, then grasp it), so once
the chain is broken those tasks are affected too — retaining them would keep walking to a site
that no longer serves the requirement.

A required delivery that no unfinished task serves (a newly anticipated or re-added need, or one
whose delivery failed) diverges at the first task serving it or a requirement after it, or at
``len(R)`` (append) if there is none. ``None`` means the queue is consistent.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

from roboassist_vla.planner.gating import GatingMap
from roboassist_vla.planner.human_track import HumanTrack
from roboassist_vla.planner.memory import TaskMemory
from roboassist_vla.planner.robot_task import RobotTask, TaskRole, TaskStatus
from roboassist_vla.planner.world_state import WorldState


class DivergenceReason(StrEnum):
    REQUIREMENT = "requirement_invalidated"
    ORDER = "order_changed"
    DEPENDENCY = "human_dependency_invalidated"
    PRECONDITION = "precondition_unestablishable"
    UNCOVERED = "uncovered_requirement"


@dataclass(frozen=True, slots=True)
class Divergence:
    index: int
    reason: DivergenceReason
    detail: str
    #: For ``UNCOVERED``: the first required delivery that no task serves.
    requirement_id: str | None = None

    def earlier(self, other: Divergence | None) -> Divergence:
        return self if other is None or self.index < other.index else other


def _order_invalid(tasks: tuple[RobotTask, ...], memory: TaskMemory) -> tuple[set[str], set[str]]:
    """Requirement ids whose delivery position is wrong, and required ids with no delivery task."""
    open_ids = [r.req_id for r in memory.open]
    open_set = set(open_ids)
    planned = [t.requirement_id for t in tasks if t.status.unfinished and t.role is TaskRole.DELIVER]
    planned_open = [r for r in planned if r in open_set]
    uncovered = {r for r in open_ids if r not in planned_open}
    wrong = set()
    for pos, req_id in enumerate(planned_open):
        required_before = set(open_ids[: open_ids.index(req_id)])
        if set(planned_open[:pos]) != required_before:
            wrong.add(req_id)
    return wrong, uncovered


def _first_invalid(
    tasks: tuple[RobotTask, ...],
    phi: GatingMap,
    track: HumanTrack,
    memory: TaskMemory,
    world: WorldState,
    wrong_order: set[str],
) -> Divergence | None:
    """Earliest task invalid for reasons 1-3 (the tasks are scanned in queue order)."""
    open_reqs = {r.req_id: r for r in memory.open}
    state = world
    for j, task in enumerate(tasks):
        if not task.status.unfinished:
            continue
        rid = task.requirement_id
        if rid is not None:
            req = open_reqs.get(rid)
            if req is None:
                return Divergence(j, DivergenceReason.REQUIREMENT, f"{rid} canceled or already delivered")
            if task.requirement_key and task.requirement_key != req.key:
                return Divergence(j, DivergenceReason.REQUIREMENT, f"{rid} changed to {req.key}")
            if rid in wrong_order:
                return Divergence(j, DivergenceReason.ORDER, f"{rid} is no longer at its required position")
        revoked = phi.gate(task.task_id).invalidated_by(track)
        if revoked:
            return Divergence(j, DivergenceReason.DEPENDENCY, f"revoked: {', '.join(revoked)}")
        # The executing task's precondition was checked at dispatch; its effect is expected.
        if task.status is TaskStatus.PENDING:
            unmet = state.unmet(task.precondition)
            if unmet:
                start = j
                while (
                    start > 0
                    and tasks[start - 1].status is TaskStatus.PENDING
                    and tasks[start - 1].requirement_id == rid
                    and rid is not None
                ):
                    start -= 1
                return Divergence(
                    start, DivergenceReason.PRECONDITION, f"#{j}: " + "; ".join(map(str, unmet))
                )
        state = state.apply(task.effect)
    return None


def find_divergence(
    tasks: tuple[RobotTask, ...], phi: GatingMap, track: HumanTrack, memory: TaskMemory, world: WorldState
) -> Divergence | None:
    """k* of the queue ``tasks`` against U, M and the revalidated state ``world``."""
    wrong_order, uncovered = _order_invalid(tasks, memory)
    found = _first_invalid(tasks, phi, track, memory, world, wrong_order)
    if uncovered:
        order = [r.req_id for r in memory.open]
        first_missing = min(order.index(r) for r in uncovered)
        later = set(order[first_missing:])
        idx = next(
            (j for j, t in enumerate(tasks) if t.status.unfinished and t.requirement_id in later),
            len(tasks),
        )
        missing = order[first_missing]
        found = Divergence(
            idx, DivergenceReason.UNCOVERED, f"{missing} has no delivery task", missing
        ).earlier(found)
    return found


def prefix_end_state(tasks: tuple[RobotTask, ...], world: WorldState) -> WorldState:
    """State expected after the unfinished tasks of ``tasks`` (the retained prefix) succeed."""
    state = world
    for task in tasks:
        if task.status.unfinished:
            state = state.apply(task.effect)
    return state
