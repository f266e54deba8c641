"""Reactive agent baseline: flat task context, remaining-plan regeneration after relevant changes.

It shares RoboAssist's observations, memory, workflow knowledge, skills, planner backend and
executor interface, but has no separate human-process track and no gating map:

* the context holds one flat progress flag per process event, set by the latest observation *or*
  by the workflow prediction once a stage is overdue (it has lasted its maximum duration); with
  no provenance, an inferred completion opens a delivery exactly like an observed one;
* a delivery is dispatched when its flags are set — contradictory evidence clears a flag but is
  not traced to the tasks that depended on it, so an executing delivery is not interrupted;
* after every relevant change (a flag changed, an instruction update, a failed task, an
  unexpected scene change, newly anticipated needs) it regenerates the whole remaining (pending)
  plan from the state expected after the executing task.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, field, replace

from roboassist_vla.planner.agent_state import AgentConfig
from roboassist_vla.planner.agent_step import StepResult, apply_feedback, dispatch_earliest
from roboassist_vla.planner.anticipation import anticipate, horizon, observed_stage, stage_of, update_stage
from roboassist_vla.planner.backends.base import PlannerBackend, PlanRequest
from roboassist_vla.planner.backends.deterministic import DeterministicBackend
from roboassist_vla.planner.divergence_point import prefix_end_state
from roboassist_vla.planner.evidence import FOCUS_WINDOW_S, interpret
from roboassist_vla.planner.exceptions import BackendFailure
from roboassist_vla.planner.history import HistoryRecord, InstructionRecord, PlanningCall, failures
from roboassist_vla.planner.human_track import HumanTrack
from roboassist_vla.planner.memory import OrderUpdate, TaskMemory
from roboassist_vla.planner.observations import Observations
from roboassist_vla.planner.residual_replanner import history_lines, instantiate_plan
from roboassist_vla.planner.robot_task import RobotTask, TaskRole, TaskStatus
from roboassist_vla.planner.skills import SkillLibrary, default_skill_library
from roboassist_vla.planner.workflow_knowledge import Procedure
from roboassist_vla.planner.world_state import WorldState


@dataclass(frozen=True, slots=True)
class ReactiveState:
    time: float
    world: WorldState
    status: tuple[tuple[str, bool], ...]
    tasks: tuple[RobotTask, ...]
    memory: TaskMemory
    history: tuple[HistoryRecord, ...] = ()
    task_seq: int = 0
    aborted: str | None = None
    blocked: WorldState | None = None
    #: The flag last set by an observation and when: the focus an utterance naming no node is about.
    last_affirmed: tuple[str, float] | None = None

    @property
    def executing(self) -> RobotTask | None:
        return next((t for t in self.tasks if t.status is TaskStatus.EXECUTING), None)

    @property
    def planning_calls(self) -> tuple[PlanningCall, ...]:
        return tuple(h for h in self.history if isinstance(h, PlanningCall))


@dataclass(frozen=True)
class ReactiveAgent:
    procedure: Procedure
    backend: PlannerBackend = field(default_factory=DeterministicBackend)
    config: AgentConfig = field(default_factory=AgentConfig)
    skills: SkillLibrary = field(default_factory=default_skill_library)
    method: str = "reactive"

    def initial_state(self, world: WorldState, time: float = 0.0) -> ReactiveState:
        return ReactiveState(time, world, (), (), TaskMemory(stage_since=time))

    def _flat_status(
        self, state: ReactiveState, obs: Observations
    ) -> tuple[dict[str, bool], tuple[str, float] | None]:
        status, last = dict(state.status), state.last_affirmed
        for event in obs.evidence:
            focus = last[0] if last is not None and event.time - last[1] <= FOCUS_WINDOW_S else None
            for record in interpret(event, self.procedure, focus):
                status[record.event] = record.affirms
                if record.affirms:
                    last = (record.event, record.time)
        stage = state.memory.stage_index
        if stage < len(self.procedure.stages):
            spec = self.procedure.stages[stage]
            if obs.time - state.memory.stage_since >= spec.duration_s[1]:
                status[spec.completion.node_id] = True  # overdue: predicted complete, stored like evidence
        return status, last

    def step(self, state: ReactiveState, obs: Observations) -> StepResult:
        fb = apply_feedback(state.tasks, state.memory, state.history, state.world, replace(obs, world=None))
        world = fb.world if obs.world is None else obs.world
        status, last_affirmed = self._flat_status(state, obs)
        confirmed = {e for e, v in status.items() if v}
        delivered_now = fb.memory.delivered - state.memory.delivered
        memory = update_stage(fb.memory, observed_stage(self.procedure, confirmed), obs.time, delivered_now)
        history = list(fb.history)
        for update in obs.updates:
            if isinstance(update, OrderUpdate):
                memory, _ = anticipate(
                    self.procedure, memory, HumanTrack(), stage_of(self.procedure, update.order)
                )
            memory = memory.apply(update)
            history.append(InstructionRecord(obs.time, update))
        memory, _ = anticipate(
            self.procedure,
            memory,
            HumanTrack(),
            horizon(self.procedure, memory, obs.time, self.config.anticipation_stages),
        )
        relevant = (
            status != dict(state.status)
            or bool(obs.updates)
            or fb.failed
            or world != fb.world
            or memory.requirements != fb.memory.requirements
            or (
                not any(t.status.unfinished for t in fb.tasks)
                and bool(memory.open)
                and state.blocked != world
            )
        )
        new = replace(
            state,
            time=obs.time,
            world=world,
            status=tuple(sorted(status.items())),
            last_affirmed=last_affirmed,
            tasks=fb.tasks,
            memory=memory,
            history=tuple(history),
        )
        if new.aborted is None:
            for req in memory.open:
                n = failures(new.history, req.req_id)
                if n > self.config.max_failures_per_requirement:
                    new = replace(new, aborted=f"{req.req_id} failed {n} times")
        if new.aborted is not None:
            return StepResult((), new)
        planning: tuple[PlanningCall, ...] = ()
        if relevant:
            trigger = "request_update" if obs.updates else "relevant_change"
            new, planning = self._regenerate(new, trigger)
            if new.aborted is not None:
                return StepResult((), new, planning)
        if not (obs.executor_idle and obs.motion_permitted and new.executing is None):
            return StepResult((), new, planning)
        reqs = {r.req_id: r for r in new.memory.requirements}
        flags = dict(new.status)

        def ready(task: RobotTask) -> bool:
            req = reqs.get(task.requirement_id or "")
            return (
                task.role is not TaskRole.DELIVER
                or req is None
                or all(flags.get(g, False) for g in req.gated_by)
            )

        tasks, history_t, commands = dispatch_earliest(new.tasks, new.history, new.world, new.time, ready)
        return StepResult(commands, replace(new, tasks=tasks, history=history_t), planning)

    def _regenerate(
        self, state: ReactiveState, trigger: str
    ) -> tuple[ReactiveState, tuple[PlanningCall, ...]]:
        """Drop every pending task and plan the remaining requirements after the executing one."""
        started = _time.perf_counter()
        k = next((j for j, t in enumerate(state.tasks) if t.status is TaskStatus.PENDING), len(state.tasks))
        prefix = state.tasks[:k]
        retained = tuple(t for t in prefix if t.status.unfinished)
        served = {t.requirement_id for t in retained if t.role is TaskRole.DELIVER}
        requirements = tuple(r for r in state.memory.open if r.req_id not in served)
        request = PlanRequest(
            self.method,
            trigger,
            prefix_end_state(prefix, state.world),
            requirements,
            retained,
            HumanTrack(),
            history_lines(state.history, self.config.history_window, {r.req_id for r in requirements}),
            self.skills,
            flat_status=state.status,
            prefix_cached=any(isinstance(h, PlanningCall) for h in state.history),
        )
        try:
            result = self.backend.plan(request)
            new_tasks, _ = instantiate_plan(request, result, self.skills, state.task_seq)
        except BackendFailure as err:
            call = PlanningCall.failed(state.time, self.method, trigger, k, err, started)
            return replace(state, aborted=str(err), history=(*state.history, call)), (call,)
        latency = _time.perf_counter() - started
        usage = self.backend.account(request, result)
        call = PlanningCall.succeeded(
            state.time,
            self.method,
            trigger,
            k,
            len(retained),
            len(new_tasks),
            usage,
            latency,
            result.attempts,
        )
        new = replace(
            state,
            tasks=(*prefix, *new_tasks),
            task_seq=state.task_seq + len(new_tasks),
            history=(*state.history, call),
            blocked=state.world if result.blocked else None,
        )
        return new, (call,)
