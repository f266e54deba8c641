"""The affected window: where regeneration from k* may stop because the new plan rejoins the old one.

Residual replanning regenerates from k* only up to the point where the new plan rejoins the
retained plan. The tasks after k* (the old suffix, all pending) come in *blocks*: the consecutive
tasks generated for one requirement (walk to the object, grasp it, walk on, deliver it). Let
Q' = (q_1 … q_m) be the open requirements the retained prefix does not deliver, in the required
order. A window of w requirements, planned first from k*, rejoins the old plan when

1. the old suffix's blocks of the other requirements — in their old order, the window's old blocks
   taken out — serve exactly q_{w+1} … q_m, in this order, and each of them is still valid: its
   requirement is open with the same content (object, mode, gates) and none of its gating nodes
   was revoked since its gate was stamped (``rejoin_candidates``). A swap of two deliveries
   (A, B → B, A) thus regenerates B's block in front of A's and keeps A's block and everything
   after it: A's tasks were affected only by their position, which the window restores;
2. progressing the symbolic state through the retained prefix's and the new window's expected
   effects, every kept task's precondition holds when it is reached (``tail_holds``, checked again
   on the regenerated window by :func:`~roboassist_vla.planner.plan_validation.check_plan`).

The kept tail keeps its task ids, its φ entries and its order; only the window is sent to the
planner and regenerated. A tail task without a requirement (none is generated today) belongs to
the block after it, so it is kept or dropped with that block. FullReplan never keeps a tail.
"""

from __future__ import annotations

from collections.abc import Iterator

from roboassist_vla.planner.gating import GatingMap
from roboassist_vla.planner.human_track import HumanTrack
from roboassist_vla.planner.memory import Requirement, TaskMemory
from roboassist_vla.planner.robot_task import RobotTask
from roboassist_vla.planner.world_state import Atom, WorldState


def blocks(tasks: tuple[RobotTask, ...]) -> list[tuple[str | None, tuple[RobotTask, ...]]]:
    """Consecutive runs of ``tasks`` by requirement id (a task without one joins the next run)."""
    runs: list[tuple[str | None, list[RobotTask]]] = []
    loose: list[RobotTask] = []
    for task in tasks:
        rid = task.requirement_id
        if rid is None:
            loose.append(task)
            continue
        if runs and runs[-1][0] == rid and not loose:
            runs[-1][1].append(task)
        else:
            runs.append((rid, [*loose, task]))
            loose = []
    if loose:
        runs.append((None, loose))
    return [(rid, tuple(ts)) for rid, ts in runs]


def _block_valid(rid: str | None, tasks: tuple[RobotTask, ...], memory: TaskMemory, phi: GatingMap,
                 track: HumanTrack) -> bool:  # fmt: skip
    if rid is None:
        return False
    req = next((r for r in memory.open if r.req_id == rid), None)
    if req is None:
        return False
    return all(
        (not t.requirement_key or t.requirement_key == req.key)
        and not phi.gate(t.task_id).invalidated_by(track)
        for t in tasks
    )


def rejoin_candidates(
    old_suffix: tuple[RobotTask, ...],
    requirements: tuple[Requirement, ...],
    memory: TaskMemory,
    phi: GatingMap,
    track: HumanTrack,
) -> Iterator[tuple[int, tuple[RobotTask, ...]]]:
    """(w, kept tail) for every window size w ≥ 1 whose tail passes condition 1, smallest first.

    The last candidate is always (m, ()): regenerate every requirement, keep nothing.
    """
    runs = blocks(old_suffix)
    ids = [r.req_id for r in requirements]
    m = len(ids)
    for w in range(1, m):
        window = set(ids[:w])
        tail = [(rid, ts) for rid, ts in runs if rid not in window]
        if [rid for rid, _ in tail] != ids[w:]:
            continue
        if all(_block_valid(rid, ts, memory, phi, track) for rid, ts in tail):
            yield w, tuple(t for _, ts in tail for t in ts)
    yield m, ()


def tail_holds(state: WorldState, tail: tuple[RobotTask, ...]) -> bool:
    """Every precondition of ``tail`` holds when progressed from ``state`` through its effects."""
    for task in tail:
        if state.unmet(task.precondition):
            return False
        state = state.apply(task.effect)
    return True


def entry_facts(tail: tuple[RobotTask, ...], relevant: frozenset[str]) -> tuple[Atom, ...]:
    """The preconditions of ``tail`` that no earlier tail task establishes, restricted to atoms whose
    predicate is in ``relevant`` (what a window can change: hands, handover slots)."""
    established: set[Atom] = set()
    needs: list[Atom] = []
    for task in tail:
        for literal in task.precondition:
            atom = literal.atom
            if literal.positive and atom not in established and atom[0] in relevant and atom not in needs:
                needs.append(atom)
        established |= task.effect.add
        established -= task.effect.delete
    return tuple(needs)
