"""Scripted FSM baseline: manually defined states, transitions, retries and safety-stop branches.

For each need of the procedure, in the order the workflow file scripts them:

    FETCH ─▶ GRASP ─▶ TRANSPORT ─▶ AWAIT_TRIGGER ─▶ DELIVER ─▶ (next need)

FETCH walks to where perception currently sees the object, GRASP picks it with a free hand,
TRANSPORT walks to the operating table (handover) or handover table (place), AWAIT_TRIGGER waits
until an affirming observation of every gating event has been seen, DELIVER hands over or places
on a free slot. A failed skill re-enters the same state up to the retry limit (then FAILED); a
failed precondition re-enters FETCH; when runtime supervision forbids motion the machine enters
SAFETY_STOP and resumes the interrupted state once motion is permitted again. There are no
transitions for instruction updates (the script's order is fixed) and none for contradicting
evidence (a seen trigger stays latched) — the structural limits the paper's comparison names.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from enum import StrEnum

from roboassist_vla.planner.agent_state import AgentConfig
from roboassist_vla.planner.agent_step import StepResult, apply_feedback
from roboassist_vla.planner.evidence import interpret
from roboassist_vla.planner.history import HistoryRecord, InstructionRecord, SkillInvocation
from roboassist_vla.planner.memory import Requirement, TaskMemory
from roboassist_vla.planner.observations import Dispatch, Observations
from roboassist_vla.planner.robot_task import RobotTask, TaskRole, TaskStatus
from roboassist_vla.planner.skills import SkillLibrary, default_skill_library
from roboassist_vla.planner.vocabulary import HANDOVER_TABLE, OPERATING_TABLE, grasp_skill, site_location
from roboassist_vla.planner.workflow_knowledge import DeliveryMode, Procedure
from roboassist_vla.planner.world_state import WorldState


class Phase(StrEnum):
    FETCH = "fetch"
    GRASP = "grasp"
    TRANSPORT = "transport"
    AWAIT_TRIGGER = "await_trigger"
    DELIVER = "deliver"
    SAFETY_STOP = "safety_stop"
    DONE = "done"
    FAILED = "failed"


_NEXT = {
    Phase.FETCH: Phase.GRASP,
    Phase.GRASP: Phase.TRANSPORT,
    Phase.TRANSPORT: Phase.AWAIT_TRIGGER,
    Phase.AWAIT_TRIGGER: Phase.DELIVER,
}


@dataclass(frozen=True, slots=True)
class FSMState:
    time: float
    world: WorldState
    script: tuple[Requirement, ...]
    index: int = 0
    phase: Phase = Phase.FETCH
    resume: Phase = Phase.FETCH
    retries: int = 0
    triggers: frozenset[str] = frozenset()
    tasks: tuple[RobotTask, ...] = ()
    memory: TaskMemory = field(default_factory=TaskMemory)
    history: tuple[HistoryRecord, ...] = ()

    @property
    def current(self) -> Requirement | None:
        return self.script[self.index] if self.index < len(self.script) else None

    @property
    def executing(self) -> RobotTask | None:
        return next((t for t in self.tasks if t.status is TaskStatus.EXECUTING), None)

    @property
    def aborted(self) -> str | None:
        return (
            f"retries exhausted at {self.current.req_id if self.current else '-'}"
            if self.phase is Phase.FAILED
            else None
        )


@dataclass(frozen=True)
class ScriptedFSM:
    procedure: Procedure
    config: AgentConfig = field(default_factory=AgentConfig)
    skills: SkillLibrary = field(default_factory=default_skill_library)
    method: str = "fsm"

    def initial_state(self, world: WorldState, time: float = 0.0) -> FSMState:
        script = tuple(Requirement.from_need(n) for n in self.procedure.needs)
        return FSMState(time, world, script, memory=TaskMemory(script))

    def _on_feedback(self, state: FSMState, obs: Observations) -> FSMState:
        fb = apply_feedback(state.tasks, state.memory, state.history, state.world, obs)
        state = replace(state, tasks=fb.tasks, memory=fb.memory, history=fb.history, world=fb.world)
        for task_id in fb.finished:
            status = next(t.status for t in fb.tasks if t.task_id == task_id)
            phase = state.resume if state.phase is Phase.SAFETY_STOP else state.phase
            if status is TaskStatus.COMPLETED:
                if phase is Phase.DELIVER:
                    state = replace(state, index=state.index + 1, phase=Phase.FETCH, retries=0)
                else:
                    state = replace(state, phase=_NEXT.get(phase, phase), retries=0)
            elif state.retries >= self.config.max_failures_per_requirement:
                state = replace(state, phase=Phase.FAILED)
            else:
                state = replace(state, retries=state.retries + 1, phase=phase)
        if state.current is None and state.phase is not Phase.FAILED:
            state = replace(state, phase=Phase.DONE)
        return state

    def step(self, state: FSMState, obs: Observations) -> StepResult:
        state = self._on_feedback(replace(state, time=obs.time), obs)
        seen = {r.event for e in obs.evidence for r in interpret(e, self.procedure) if r.affirms}
        state = replace(
            state,
            triggers=state.triggers | seen,
            history=state.history + tuple(InstructionRecord(obs.time, u) for u in obs.updates),
        )
        if state.phase in (Phase.DONE, Phase.FAILED):
            return StepResult((), state)
        if not obs.motion_permitted:
            if state.phase is not Phase.SAFETY_STOP:
                state = replace(state, resume=state.phase, phase=Phase.SAFETY_STOP)
            return StepResult((), state)
        if state.phase is Phase.SAFETY_STOP:
            state = replace(state, phase=state.resume)
        if not obs.executor_idle or state.executing is not None:
            return StepResult((), state)
        return self._act(state)

    def _act(self, state: FSMState) -> StepResult:
        req, world = state.current, state.world
        assert req is not None
        hand = world.hand_of(req.obj)
        target = OPERATING_TABLE if req.mode is DeliveryMode.HANDOVER else HANDOVER_TABLE
        phase = state.phase
        if phase is Phase.FETCH and hand is not None:
            phase = Phase.TRANSPORT
        if phase is Phase.FETCH:
            site = world.site_of(req.obj)
            if site is None:
                return StepResult((), state)
            if world.robot_location == site_location(site):
                phase = Phase.GRASP
            else:
                return self._run(state, phase, "navigate", {"target": site_location(site)}, req)
        if phase is Phase.GRASP:
            site, free = world.site_of(req.obj), world.free_hands()
            if site is None or not free or world.robot_location != site_location(site):
                return StepResult((), replace(state, phase=Phase.FETCH))
            return self._run(state, phase, grasp_skill(req.obj), {"hand": free[0], "site": site}, req)
        if phase is Phase.TRANSPORT:
            if world.robot_location != target:
                return self._run(state, phase, "navigate", {"target": target}, req)
            phase = Phase.AWAIT_TRIGGER
        if phase is Phase.AWAIT_TRIGGER:
            if not set(req.gated_by) <= state.triggers:
                return StepResult((), replace(state, phase=phase))
            phase = Phase.DELIVER
        if hand is None:
            return StepResult((), replace(state, phase=Phase.FETCH))
        if req.mode is DeliveryMode.HANDOVER:
            return self._run(
                state, phase, "handover", {"object": req.obj, "hand": hand}, req, TaskRole.DELIVER
            )
        slots = world.free_slots()
        if not slots:
            return StepResult((), replace(state, phase=phase))
        return self._run(
            state, phase, "place", {"object": req.obj, "hand": hand, "site": slots[0]}, req, TaskRole.DELIVER
        )

    def _run(
        self,
        state: FSMState,
        phase: Phase,
        skill: str,
        params: dict[str, str],
        req: Requirement,
        role: TaskRole = TaskRole.PREPARE,
    ) -> StepResult:
        task = self.skills.instantiate(f"f{len(state.tasks)}", skill, params, req.req_id, role, req.key)
        if state.world.unmet(task.precondition):
            return StepResult((), replace(state, phase=Phase.FETCH))
        running = task.with_status(TaskStatus.EXECUTING)
        record = SkillInvocation(state.time, task.task_id, skill, task.params, task.requirement_id)
        new = replace(state, phase=phase, tasks=(*state.tasks, running), history=(*state.history, record))
        return StepResult((Dispatch(running),), new)
