"""Residual replanning: keep R^{<k}, regenerate the affected window compatible with the prefix's effects.

Given a start index k (k* for RoboAssist, the first pending task for FullReplan):

1. the prefix R^{<k} is retained unchanged — completed/failed/canceled records and the still-valid
   pending (or executing) tasks; of the old suffix (all pending), RoboAssist keeps the still-valid
   tail after the affected window (:mod:`~roboassist_vla.planner.affected_window`) and FullReplan
   drops everything;
2. the suffix starts from s' = the revalidated state s_t progressed through the expected effects
   of the retained unfinished tasks, so the new tasks remain compatible with them;
3. the backend regenerates tasks for the open requirements the prefix (and the kept tail) does
   not deliver, in the required order; the plan is validated (schema, preconditions along s',
   delivery order, and the kept tail's preconditions after it) before it is committed — nothing
   reaches the executor unvalidated;
4. φ is updated: entries of dropped tasks are removed, delivery tasks get gates over their
   requirement's nodes stamped with the nodes' current revocation counts.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, replace

from roboassist_vla.planner.affected_window import rejoin_candidates, tail_holds
from roboassist_vla.planner.agent_state import AgentState, ReplanPolicy
from roboassist_vla.planner.backends.base import PlannerBackend, PlanRequest, PlanResult
from roboassist_vla.planner.backends.prompt import task_signature
from roboassist_vla.planner.backends.tokens import TokenUsage
from roboassist_vla.planner.divergence_point import Divergence, prefix_end_state
from roboassist_vla.planner.exceptions import RejoinError
from roboassist_vla.planner.gating import make_gate
from roboassist_vla.planner.history import (
    HistoryRecord,
    InstructionRecord,
    PlanningCall,
    SkillInvocation,
    SkillOutcome,
)
from roboassist_vla.planner.memory import CancelRequest, OrderUpdate, RequestUpdate
from roboassist_vla.planner.plan_validation import check_plan
from roboassist_vla.planner.robot_task import RobotTask, TaskRole, TaskStatus
from roboassist_vla.planner.skills import SkillLibrary
from roboassist_vla.planner.world_state import WorldState


def suffix_start(policy: ReplanPolicy, tasks: tuple[RobotTask, ...], divergence: Divergence) -> int:
    """Index from which tasks are regenerated under ``policy``."""
    if policy is ReplanPolicy.RESIDUAL:
        return divergence.index
    first_pending = next((j for j, t in enumerate(tasks) if t.status is TaskStatus.PENDING), len(tasks))
    return min(first_pending, divergence.index)


def describe_update(update: RequestUpdate) -> str:
    if isinstance(update, OrderUpdate):
        return "order " + " > ".join(update.order)
    if isinstance(update, CancelRequest):
        return f"cancel {update.obj}"
    return f"add {update.obj} ({update.mode.value})"


def history_lines(
    history: tuple[HistoryRecord, ...], window: int, requirements: set[str] | None = None
) -> tuple[str, ...]:
    """The last ``window`` records as short text lines for the planning prompt.

    With ``requirements``, only the records a planner of those requirements reads: instruction
    updates and the skill invocations and outcomes of their tasks (one rule for every method, so
    a method that regenerates more requirements reads more history).
    """
    if requirements is not None:
        history = tuple(h for h in history if _concerns(h, requirements))
    lines = []
    for h in history[-window:] if window else ():
        if isinstance(h, InstructionRecord):
            lines.append(f"{h.time:.1f}s surgeon: {describe_update(h.update)}")
        elif isinstance(h, SkillInvocation):
            lines.append(f"{h.time:.1f}s start {task_signature(h.skill, dict(h.params))}")
        elif isinstance(h, SkillOutcome):
            lines.append(f"{h.time:.1f}s {h.status.value} {h.task_id} {h.detail}".rstrip())
        else:
            lines.append(f"{h.time:.1f}s replanned from #{h.k_star} ({h.trigger})")
    return tuple(lines)


def _concerns(record: HistoryRecord, requirements: set[str]) -> bool:
    if isinstance(record, InstructionRecord):
        return True
    if isinstance(record, SkillOutcome):
        return record.requirement_id in requirements
    if isinstance(record, SkillInvocation):
        return record.requirement_id in requirements
    return False


def instantiate_plan(
    request: PlanRequest, result: PlanResult, skills: SkillLibrary, seq: int
) -> tuple[tuple[RobotTask, ...], dict[str, tuple[str, ...]]]:
    """Validate ``result`` against ``request`` and turn it into task nodes ``t{seq}``, ``t{seq+1}`` …

    Returns the tasks and, for each delivery task, the human-process nodes that gate it.
    """
    check_plan(result.tasks, request, result.blocked)
    reqs = {r.req_id: r for r in request.requirements}
    tasks, gates = [], {}
    for n, planned in enumerate(result.tasks):
        req = reqs.get(planned.requirement_id or "")
        task = skills.instantiate(
            f"t{seq + n}",
            planned.skill,
            dict(planned.params),
            planned.requirement_id,
            planned.role,
            req.key if req else (),
        )
        tasks.append(task)
        if planned.role is TaskRole.DELIVER and req is not None and req.gated_by:
            gates[task.task_id] = req.gated_by
    return tuple(tasks), gates


@dataclass(frozen=True, slots=True)
class ReplanOutcome:
    state: AgentState
    call: PlanningCall
    result: PlanResult


def regenerate(
    state: AgentState,
    k: int,
    trigger: str,
    backend: PlannerBackend,
    skills: SkillLibrary,
    method: str,
    history_window: int,
    started: float,
    tight: bool = False,
    k_star: int | None = None,
) -> ReplanOutcome:
    """Retain ``state.tasks[:k]``, regenerate the rest, commit. ``started`` is a perf_counter stamp.

    With ``tight`` (residual replanning) only the affected window is regenerated: the smallest
    window after which the old suffix's still-valid tail runs unchanged
    (:mod:`~roboassist_vla.planner.affected_window`); a window whose plan the tail cannot follow
    is widened and planned again (each call counted). ``k_star`` is recorded as the call's
    divergence point when it lies before ``k`` (an executing task at k* that the plan keeps).
    """
    prefix, old_suffix = state.tasks[:k], state.tasks[k:]
    for t in old_suffix:
        if t.status is not TaskStatus.PENDING:
            raise ValueError(
                f"task {t.task_id} in the suffix is {t.status.value}; interrupt it before replanning"
            )
    retained = tuple(t for t in prefix if t.status.unfinished)
    start = prefix_end_state(prefix, state.world)
    served = {t.requirement_id for t in retained if t.role is TaskRole.DELIVER}
    requirements = tuple(r for r in state.memory.open if r.req_id not in served)
    if tight:
        candidates = [
            (w, tail)
            for w, tail in rejoin_candidates(old_suffix, requirements, state.memory, state.phi, state.track)
            if tail_holds(old_end_state(prefix, old_suffix, tail, state.world), tail)
        ]
    else:
        candidates = [(len(requirements), ())]
    usage = TokenUsage()
    attempts = 0
    for w, tail in candidates:
        request = PlanRequest(
            method,
            trigger,
            start,
            requirements[:w],
            retained,
            state.track,
            history_lines(state.history, history_window, {r.req_id for r in requirements[:w]}),
            skills,
            prefix_cached=any(isinstance(h, PlanningCall) for h in state.history) or attempts > 0,
            kept_after=tail,
        )
        try:
            result = backend.plan(request)
            kept = tail if result.blocked is None else ()
            new_tasks, gate_nodes = instantiate_plan(request, result, skills, state.task_seq)
        except RejoinError:
            attempts += 1
            usage = usage + backend.account(request, result)
            continue
        break
    gates = {tid: make_gate(nodes, state.track) for tid, nodes in gate_nodes.items()}
    seq = state.task_seq + len(new_tasks)
    tasks = (*prefix, *new_tasks, *kept)
    phi = state.phi.restricted_to(t.task_id for t in (*prefix, *kept)).extended(gates)
    latency = _time.perf_counter() - started
    usage = usage + backend.account(request, result)
    call = PlanningCall.succeeded(
        state.time, method, trigger, k if k_star is None else min(k, k_star), len(retained), len(new_tasks),
        usage, latency,
        result.attempts + attempts, kept=len(kept),
    )  # fmt: skip
    blocked = (result.blocked, state.world) if result.blocked else None
    new_state = replace(
        state, tasks=tasks, phi=phi, task_seq=seq, history=(*state.history, call), blocked=blocked
    )
    return ReplanOutcome(new_state, call, result)


def old_end_state(
    prefix: tuple[RobotTask, ...],
    old_suffix: tuple[RobotTask, ...],
    tail: tuple[RobotTask, ...],
    world: WorldState,
) -> WorldState:
    """The state the old plan expects before ``tail`` once the window's old tasks have run (a check
    before any call: a tail that fails after the old window's effects is not offered to the planner)."""
    kept = {t.task_id for t in tail}
    return prefix_end_state((*prefix, *(t for t in old_suffix if t.task_id not in kept)), world)
