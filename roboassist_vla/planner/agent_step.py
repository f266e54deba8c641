"""Algorithm 1 (interactive planning with residual replanning) as a step function.

``RoboAssistAgent.step(state, observations) -> StepResult(commands, state)``; the agent object
holds only static things (workflow procedure, skill library K, backend, configuration), so the
same observation log replayed from the same initial state gives the same states and commands
(:func:`replay`). One call is one decision cycle:

    update s, M, H, U, task statuses and mutable facts             (feedback, perception, evidence)
    infer assistance needs; locate the earliest affected task k*   (anticipation, divergence_point)
    if the executing task is invalidated: interrupt it, wait for the executor's resulting state
    if k* ≠ ∅: preserve R^{<k*}, regenerate the affected suffix, update φ
    if the executor is idle and supervision permits motion:
        v_j = earliest pending task; dispatch it iff g_j(U) = 1 and p_j(s) = 1
    record feedback in R, M, H
"""

from __future__ import annotations

import time as _time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field, replace

from roboassist_vla.planner.agent_state import AgentConfig, AgentState, ReplanPolicy
from roboassist_vla.planner.anticipation import anticipate, horizon, observed_stage, stage_of, update_stage
from roboassist_vla.planner.backends.base import PlannerBackend
from roboassist_vla.planner.backends.deterministic import DeterministicBackend
from roboassist_vla.planner.divergence_point import Divergence, DivergenceReason, find_divergence
from roboassist_vla.planner.evidence import apply_evidence
from roboassist_vla.planner.exceptions import BackendFailure, UnknownTask
from roboassist_vla.planner.gating import GatingMap
from roboassist_vla.planner.history import (
    HistoryRecord,
    InstructionRecord,
    PlanningCall,
    SkillInvocation,
    SkillOutcome,
)
from roboassist_vla.planner.human_track import HumanTrack
from roboassist_vla.planner.memory import OrderUpdate, TaskMemory
from roboassist_vla.planner.observations import Dispatch, ExecutorCommand, Interrupt, Observations
from roboassist_vla.planner.residual_replanner import regenerate, suffix_start
from roboassist_vla.planner.robot_task import RobotTask, TaskRole, TaskStatus
from roboassist_vla.planner.skills import SkillLibrary, default_skill_library
from roboassist_vla.planner.vocabulary import HANDS, grasp_skill
from roboassist_vla.planner.workflow_knowledge import Procedure
from roboassist_vla.planner.world_state import WorldState


@dataclass(frozen=True, slots=True)
class StepResult:
    commands: tuple[ExecutorCommand, ...]
    state: AgentState
    #: Planning calls committed in this cycle (also appended to ``state.history``).
    planning: tuple[PlanningCall, ...] = ()


@dataclass(frozen=True, slots=True)
class Feedback:
    """Result of applying executor feedback to the robot track, memory, history and state."""

    tasks: tuple[RobotTask, ...]
    memory: TaskMemory
    history: tuple[HistoryRecord, ...]
    world: WorldState
    finished: frozenset[str]
    failed: bool


def apply_feedback(
    tasks: tuple[RobotTask, ...],
    memory: TaskMemory,
    history: tuple[HistoryRecord, ...],
    world: WorldState,
    obs: Observations,
) -> Feedback:
    """Task statuses, deliveries and the executor-reported state from ``obs.feedback``, then perception."""
    index = {t.task_id: j for j, t in enumerate(tasks)}
    out, hist = list(tasks), list(history)
    finished, failed = set(), False
    for fb in obs.feedback:
        j = index.get(fb.task_id)
        if j is None:
            raise UnknownTask(fb.task_id)
        task = out[j].with_status(fb.status)
        out[j] = task
        finished.add(fb.task_id)
        failed |= fb.status is not TaskStatus.COMPLETED
        if fb.status is TaskStatus.COMPLETED and task.role is TaskRole.DELIVER and task.requirement_id:
            memory = memory.mark_delivered(task.requirement_id)
        hist.append(SkillOutcome(obs.time, fb.task_id, fb.status, task.requirement_id, fb.detail))
        if fb.world is not None:
            world = fb.world
    if obs.world is not None:
        world = obs.world
    return Feedback(tuple(out), memory, tuple(hist), world, frozenset(finished), failed)


def dispatch_earliest(
    tasks: tuple[RobotTask, ...],
    history: tuple[HistoryRecord, ...],
    world: WorldState,
    time: float,
    ready: Callable[[RobotTask], bool],
) -> tuple[tuple[RobotTask, ...], tuple[HistoryRecord, ...], tuple[ExecutorCommand, ...]]:
    """Dispatch the earliest pending task iff ``ready`` (the gate) and p_j(s) hold."""
    j = next((i for i, t in enumerate(tasks) if t.status is TaskStatus.PENDING), None)
    if j is None:
        return tasks, history, ()
    task = tasks[j]
    if not ready(task) or world.unmet(task.precondition):
        return tasks, history, ()
    running = task.with_status(TaskStatus.EXECUTING)
    record = SkillInvocation(time, task.task_id, task.skill, task.params, task.requirement_id)
    return (*tasks[:j], running, *tasks[j + 1 :]), (*history, record), (Dispatch(running),)


def still_needed(task: RobotTask, state: AgentState, hands: tuple[str, ...] = HANDS) -> bool:
    """An executing task the revised plan keeps rather than interrupts.

    A preparatory task (walk, grasp, stow) is still needed while its requirement is open with the
    same content and none of its gating nodes was revoked: whatever else changed (the order, a
    later requirement), the new plan starts from its expected effect, so the grasp of an object
    whose delivery moved later is kept and the object carried in one of the usable ``hands`` —
    unless that grasp would take the last free hand while an object due before it still has to be
    grasped: the plan would then put the object back at once (one-hand robot: a grasp, a walk and a
    place, ~30-40 s on the walking G1, against an interrupted grasp that was seconds old). A delivery
    is needed only while its requirement is the next one to deliver: delivering anything else now
    breaks the order.
    """
    if state.phi.gate(task.task_id).invalidated_by(state.track):
        return False
    req = state.memory.requirement(task.requirement_id) if task.requirement_id else None
    open_reqs = state.memory.open
    open_ids = [r.req_id for r in open_reqs]
    if req is None or req.req_id not in open_ids:
        return task.requirement_id is None and task.role is not TaskRole.DELIVER
    if task.requirement_key and task.requirement_key != req.key:
        return False
    if task.role is TaskRole.DELIVER:
        return open_ids[0] == req.req_id
    if task.skill == grasp_skill(req.obj):
        due_first = open_reqs[: open_ids.index(req.req_id)]
        to_grasp = [r for r in due_first if state.world.hand_of(r.obj) is None]
        free = [h for h in state.world.free_hands() if h in hands]
        return not to_grasp or len(free) > 1
    return True


@dataclass(frozen=True)
class RoboAssistAgent:
    """Dual-track agent: U, R, φ with evidence gates and k*-based residual replanning."""

    procedure: Procedure
    backend: PlannerBackend = field(default_factory=DeterministicBackend)
    config: AgentConfig = field(default_factory=AgentConfig)
    skills: SkillLibrary = field(default_factory=default_skill_library)

    @property
    def method(self) -> str:
        return self.config.replanning.value

    def initial_state(self, world: WorldState, time: float = 0.0) -> AgentState:
        """Initialize U, H, R and φ (Algorithm 1, line 1); the first step plans."""
        return AgentState(time, world, HumanTrack(), (), GatingMap(), TaskMemory(stage_since=time))

    def _perceive(self, state: AgentState, obs: Observations) -> tuple[AgentState, bool]:
        fb = apply_feedback(state.tasks, state.memory, state.history, state.world, obs)
        delivered_now = fb.memory.delivered - state.memory.delivered
        interrupting = None if state.interrupting in fb.finished else state.interrupting
        state = replace(
            state,
            time=obs.time,
            tasks=fb.tasks,
            memory=fb.memory,
            history=fb.history,
            world=fb.world,
            interrupting=interrupting,
        )
        track, _ = apply_evidence(state.track, obs.evidence, self.procedure)
        confirmed = {n.node_id for n in track.nodes if n.confirmed}
        memory = update_stage(
            state.memory, observed_stage(self.procedure, confirmed), obs.time, delivered_now
        )
        history = list(state.history)
        for update in obs.updates:
            if isinstance(update, OrderUpdate):
                # An order update names needs the agent may not have anticipated yet: anticipate them first.
                memory, track = anticipate(
                    self.procedure, memory, track, stage_of(self.procedure, update.order)
                )
            memory = memory.apply(update)
            history.append(InstructionRecord(obs.time, update))
        last = horizon(self.procedure, memory, obs.time, self.config.anticipation_stages)
        memory, track = anticipate(self.procedure, memory, track, last)
        return replace(state, track=track, memory=memory, history=tuple(history)), bool(obs.updates)

    def _divergence(self, state: AgentState) -> Divergence | None:
        div = find_divergence(state.tasks, state.phi, state.track, state.memory, state.world)
        if (
            div is not None
            and div.reason is DivergenceReason.UNCOVERED
            and state.blocked is not None
            and state.blocked == (div.requirement_id, state.world)
        ):
            return None  # same blocked requirement in the same world: wait for the scene to change
        return div

    def _over_retry_limit(self, state: AgentState) -> str | None:
        for req in state.memory.open:
            n = state.failures(req.req_id)
            if n > self.config.max_failures_per_requirement:
                return f"{req.req_id} failed {n} times (limit {self.config.max_failures_per_requirement})"
        return None

    def step(self, state: AgentState, obs: Observations) -> StepResult:
        before = state
        state, updated = self._perceive(state, obs)
        quiet = (
            not (obs.feedback or obs.evidence or obs.updates)
            and state.world == before.world
            and state.memory is before.memory
            and state.track is before.track
        )
        if state.aborted is None and obs.feedback:
            reason = self._over_retry_limit(state)
            if reason is not None:
                state = replace(state, aborted=reason)
        if state.aborted is not None or state.interrupting is not None:
            return StepResult((), state)
        started = _time.perf_counter()
        # Nothing observed changed U, M or s since the last cycle, which left R consistent: k* = ∅.
        div = None if quiet else self._divergence(state)
        planning: tuple[PlanningCall, ...] = ()
        if div is not None:
            k = suffix_start(self.config.replanning, state.tasks, div)
            executing = state.executing
            if executing is not None and state.tasks.index(executing) >= k:
                if still_needed(executing, state, self.skills.hands):
                    # The new plan starts from its expected effect instead of walking back for it.
                    k = state.tasks.index(executing) + 1
                else:
                    reason = f"{div.reason.value}: {div.detail}"
                    return StepResult(
                        (Interrupt(executing.task_id, reason),),
                        replace(state, interrupting=executing.task_id),
                    )
            trigger = "request_update" if updated else div.reason.value
            try:
                outcome = regenerate(
                    state,
                    k,
                    trigger,
                    self.backend,
                    self.skills,
                    self.method,
                    self.config.history_window,
                    started,
                    tight=self.config.replanning is ReplanPolicy.RESIDUAL,
                    k_star=div.index,
                )
            except BackendFailure as err:
                call = PlanningCall.failed(state.time, self.method, trigger, k, err, started)
                return StepResult(
                    (), replace(state, aborted=str(err), history=(*state.history, call)), (call,)
                )
            state, planning = outcome.state, (outcome.call,)
        commands: tuple[ExecutorCommand, ...] = ()
        if obs.executor_idle and obs.motion_permitted and state.executing is None:
            state, commands = self._dispatch(state)
        return StepResult(commands, state, planning)

    def _dispatch(self, state: AgentState) -> tuple[AgentState, tuple[ExecutorCommand, ...]]:
        tasks, history, commands = dispatch_earliest(
            state.tasks, state.history, state.world, state.time, lambda t: state.phi.g(t.task_id, state.track)
        )
        return replace(state, tasks=tasks, history=history), commands


def agent_step(agent: RoboAssistAgent, state: AgentState, observations: Observations) -> StepResult:
    """Functional alias of :meth:`RoboAssistAgent.step`."""
    return agent.step(state, observations)


def replay(
    agent: RoboAssistAgent, state: AgentState, log: Iterable[Observations]
) -> tuple[AgentState, tuple[StepResult, ...]]:
    """Re-run the agent over an observation log; deterministic for a deterministic backend."""
    results = []
    for obs in log:
        result = agent.step(state, obs)
        results.append(result)
        state = result.state
    return state, tuple(results)
