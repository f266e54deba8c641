"""Algorithm 1 over the physical simulation: the deployment's decision loop.

Each control period (30 Hz) the executor's skill (or its hold) produces the env action, which the
safety layers supervise (:mod:`.body_supervision`: L3 every tick, L2 while a handover moves the arm
(:mod:`.handover_l2`, the ``monitor`` backend), L1 on every base command, one arbiter L3 > L2 > L1)
before the whole-body controller runs it. Every ``1 / decision_hz`` s a decision cycle:

1. perception reads s_t (``--perception``, :mod:`.perception_sources`: privileged from the simulation,
   or the camera table inventory and memory for the object sites);
2. the simulated surgeon's utterances, visual events and request updates since the last cycle
   become the agent's evidence (:mod:`.simulated_surgeon`);
3. the executor's feedback (finished, failed, canceled tasks with the state they left) is collected;
4. ``agent.step(state, observations)`` (the planner's method: RoboAssist, FullReplan, Reactive or the
   scripted FSM) returns commands: a dispatch starts a skill after checking its precondition, an
   interrupt stops the running one (wait is a skill; canceled tasks never reach the executor);
5. the cycle's input and output go to the JSONL agent log (:mod:`.agent_log`) beside the recording.

The run ends when every required delivery is made, the budget passes, the robot falls, or the agent
gives up and the executor is idle.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

from roboassist_vla.control import Pose2D
from roboassist_vla.envs.predicates import Delivery, workflow_check
from roboassist_vla.envs.workflow import WorkflowEnv
from roboassist_vla.planner.agent_state import ReplanPolicy
from roboassist_vla.planner.agent_step import RoboAssistAgent
from roboassist_vla.planner.backends.config import make_backend
from roboassist_vla.planner.baselines.reactive_agent import ReactiveAgent
from roboassist_vla.planner.baselines.scripted_fsm import ScriptedFSM
from roboassist_vla.planner.history import PlanningCall
from roboassist_vla.planner.observations import Dispatch, Interrupt, Observations
from roboassist_vla.planner.skills import default_skill_library
from roboassist_vla.planner.symbolic_episode import Method
from roboassist_vla.planner.workflow_knowledge import Procedure, default_workflow
from roboassist_vla.runtime.agent_log import AgentLog
from roboassist_vla.runtime.body_supervision import BodySupervision
from roboassist_vla.runtime.deployment_config import DeploymentConfig
from roboassist_vla.runtime.executor import SkillExecutor
from roboassist_vla.runtime.handover_l2 import HandoverL2, make_monitor
from roboassist_vla.runtime.perception_sources import make_perception
from roboassist_vla.runtime.simulated_surgeon import SimulatedSurgeon, restrict, scaled
from roboassist_vla.runtime.skill_sources import EXPERT_HANDS, check_source
from roboassist_vla.runtime.skills.context import SkillContext
from roboassist_vla.runtime.skills.manipulate import ManipulationSkill
from roboassist_vla.runtime.work_stations import instrument_row, row_positions
from roboassist_vla.safety.arbiter import Layer
from roboassist_vla.sim.physics import enable_noslip
from roboassist_vla.sim.robot import RIGHT_ARM_JOINTS
from roboassist_vla.sim.scene.operating_room import OperatingRoomConfig

STANDBY_BACK_M = 0.7  # standby: this far behind the start station (clear of every table)


def make_method(cfg: DeploymentConfig, procedure: Procedure) -> Method:
    """The planner method ``cfg.method`` over ``procedure`` (same backend and agent options for all)."""
    if cfg.method == "fsm":
        return ScriptedFSM(procedure, config=cfg.agent)  # one object at a time, the first free hand
    backend = make_backend(cfg.backend)
    skills = default_skill_library(hands=EXPERT_HANDS)
    if cfg.method == "reactive":
        return ReactiveAgent(procedure, backend, cfg.agent, skills)
    policy = ReplanPolicy.FULL if cfg.method == "fullreplan" else ReplanPolicy.RESIDUAL
    return RoboAssistAgent(procedure, backend, replace(cfg.agent, replanning=policy), skills)


def deployment_procedure(cfg: DeploymentConfig) -> Procedure:
    """The configured procedure: its needs restricted to ``cfg.objects``, durations scaled."""
    procedure = default_workflow().procedure(cfg.procedure)
    return scaled(restrict(procedure, tuple(cfg.objects)), cfg.surgeon.time_scale)


@dataclass
class UpdateRecord:
    """One request update: when it was accepted, the planning it caused, the tokens after it."""

    time: float
    order: tuple[str, ...]
    latency_s: float | None = None  # wall clock, accepting the update -> the revised queue committed
    tokens_after: int = 0


def trial_failure(needs: Sequence[tuple[str, str]], deliveries: Sequence[Delivery], early: Sequence[str],
                  fell: bool, budget_s: float, stopped_at_s: float | None = None) -> str:  # fmt: skip
    """Why a deployment trial failed ("" when it succeeded), by the paper's rule: every required
    (object, mode) delivered in the required order within the task budget ``budget_s`` (s), with no
    unplanned assistance (``early``: objects delivered before their gating event happened) and the
    robot still standing. The robot's own motion after the last delivery (the handover's retract,
    the step back out) may run on past the budget. ``stopped_at_s``: the run was cut at this
    simulated time (``max_sim_s``) before the budget ended."""
    if fell:
        return "the robot fell"
    if early:
        return f"unplanned assistance: {', '.join(early)} delivered before its gate was met"
    if not workflow_check(tuple(needs), deliveries).success:
        failure = f"deliveries {[d.object for d in deliveries]} vs required {[obj for obj, _ in needs]}"
        return failure + (f" (stopped at max_sim_s={stopped_at_s} s)" if stopped_at_s is not None else "")
    if late := [d.object for d in deliveries if d.time > budget_s]:
        return f"over the task budget: {', '.join(late)} delivered after {budget_s:.0f} s"
    return ""


@dataclass
class DeploymentResult:
    """What a run did; :mod:`.deploy_report` writes it up."""

    cfg: DeploymentConfig
    procedure: Procedure
    required: list[str]
    deliveries: list[tuple[str, str, float]]
    success: bool
    failure: str
    sim_time_s: float
    wall_time_s: float
    budget_s: float
    fell: bool
    aborted: str | None
    timeline: list[Any]
    updates: list[UpdateRecord]
    planning: list[tuple[float, PlanningCall]]
    interventions: dict[str, int]
    latches: list[tuple[float, str]]
    utterances: list[tuple[float, str]]
    cycles: int
    frames: int = 0
    notes: list[str] = field(default_factory=list)
    l2_modes: list[tuple[float, str, str]] = field(default_factory=list)  # (time s, mode, reason)
    l2_assessments: int = 0
    l2_not_nominal_ticks: int = 0
    # Camera perception only: its object sites against the privileged reading (counts per world read:
    # same / camera_only / privileged_only / different) and its inventory update times (wall ms).
    perception_agreement: dict[str, int] = field(default_factory=dict)
    perception_update_ms: list[float] = field(default_factory=list)

    @property
    def real_time_factor(self) -> float:
        return self.sim_time_s / self.wall_time_s if self.wall_time_s > 0 else math.inf


class Deployment:
    """One run of ``cfg``; :meth:`run` executes it. ``on_step`` (optional) is called after every
    control period with the deployment (the Rerun logger hooks in here)."""

    def __init__(self, cfg: DeploymentConfig, on_step: Callable[[Deployment], None] | None = None) -> None:
        check_source(cfg.skills.source)
        self.cfg = cfg
        self.procedure = deployment_procedure(cfg)
        self.objects = tuple(dict.fromkeys(n.obj for n in self.procedure.needs))
        sterile = OperatingRoomConfig().tables.sterile_table
        self.env = WorkflowEnv(
            procedure=cfg.procedure, base=cfg.base, obs_type="state", arms="both", on_table=self.objects,
            spawn=instrument_row(sterile, self.objects),
        )  # fmt: skip
        if cfg.noslip_iterations:
            enable_noslip(self.env.model, cfg.noslip_iterations)
        l2 = None
        if cfg.l2:
            monitor, frames = make_monitor(cfg.monitor, cfg.safety, self.env.model, lambda: self.env.time)
            l2 = HandoverL2(self.env.model, self.env.scene.surgeon, RIGHT_ARM_JOINTS, cfg.safety, monitor,
                            frames, cfg.l2_rate_hz)  # fmt: skip
        self.safety = BodySupervision(self.env, cfg.safety, cfg.l3, l2)
        self.safety.handover_active = self._handover_moving
        self.method = make_method(cfg, self.procedure)
        self.on_step = on_step
        self.step_count = 0

    def _handover_moving(self) -> bool:
        """A handover skill's policy moves the arm toward the surgeon (L2 judges these ticks)."""
        skill = getattr(self, "executor", None) and self.executor.skill
        return isinstance(skill, ManipulationSkill) and skill.kind == "handover" and skill.phase == "act"

    def _standby(self) -> Pose2D:
        s = self.env.station
        return Pose2D(s.x - STANDBY_BACK_M * math.cos(s.yaw), s.y - STANDBY_BACK_M * math.sin(s.yaw), s.yaw)

    def run(self, log: AgentLog | None = None) -> DeploymentResult:
        cfg, env = self.cfg, self.env
        wall = time.perf_counter()
        obs, info = env.reset(seed=cfg.seed)
        self.surgeon = SimulatedSurgeon(env, self.procedure, cfg.seed, cfg.surgeon.episode_config())
        self.perception = make_perception(cfg.perception, env, self._standby())
        ctx = SkillContext(env, cfg.skills.source, row_positions(self.objects), self._standby(), cfg.seed,
                           cfg.skills.limits, on_handover=self.surgeon.on_handover)  # fmt: skip
        self.executor = SkillExecutor(
            ctx, lambda: self.perception.world(self.objects), lambda: self.safety.latched
        )
        self.surgeon.start()
        budget = sum(s.duration_s[1] for s in self.procedure.stages) + cfg.budget_per_need_s * len(
            self.procedure.needs
        )
        world = self.perception.world(self.objects)
        state = self.method.initial_state(world, env.time)
        if log is not None:
            log.header(self.method.method, self.procedure.procedure_id, [n.obj for n in self.procedure.needs],
                       world, env.time)  # fmt: skip
        period = 1.0 / cfg.decision_hz
        next_cycle, cycles = env.time, 0
        resets = sorted(cfg.operator_reset_s)
        updates: list[UpdateRecord] = []
        planning: list[tuple[float, PlanningCall]] = []
        self.state = state
        fell = False
        end = min(budget, cfg.max_sim_s) if cfg.max_sim_s > 0.0 else budget
        while env.time <= end:
            if resets and env.time >= resets[0]:
                resets.pop(0)
                self.safety.reset()
            if env.time >= next_cycle - 1e-9:
                next_cycle += period
                cycles += 1
                evidence, new_updates = self.surgeon.poll()
                # The scene is perceived between skills: mid-skill, an object in transit is on no site and
                # in no firm grasp; the executor's feedback carries the state each skill leaves.
                idle = self.executor.idle
                observations = Observations(
                    env.time, evidence, new_updates, self.executor.take_feedback(),
                    self.perception.world(self.objects) if idle else None, idle, not self.safety.latched,
                )  # fmt: skip
                result = self.method.step(state, observations)
                state = self.state = result.state
                for update in new_updates:
                    updates.append(UpdateRecord(env.time, tuple(update.order)))
                if result.planning:
                    planning += [(env.time, c) for c in result.planning]
                    pending = [u for u in updates if u.latency_s is None]
                    for u in pending:
                        u.latency_s = sum(c.latency_s for c in result.planning)
                if log is not None:
                    log.cycle(observations, result.commands, result.planning)
                for command in result.commands:
                    if isinstance(command, Dispatch):
                        self.executor.dispatch(command.task, obs, info)
                    elif isinstance(command, Interrupt):
                        self.executor.interrupt(command.task_id, command.reason)
            if self.surgeon.finished and self.executor.idle:
                break
            if getattr(state, "aborted", None) and self.executor.idle:
                break
            action = self.safety.filter(self.executor.action(obs, info))
            obs, _, _, _, info = env.step(action)
            self.step_count += 1
            if self.on_step is not None:
                self.on_step(self)
            if info.get("fell"):
                fell = True
                break
        for u in updates:
            u.tokens_after = sum(c.tokens for t, c in planning if t >= u.time)
        return self._result(state, budget, wall, fell, updates, planning, cycles)

    def _result(self, state: Any, budget: float, wall: float, fell: bool, updates: list[UpdateRecord],
                planning: list[tuple[float, PlanningCall]], cycles: int) -> DeploymentResult:  # fmt: skip
        env, surgeon = self.env, self.surgeon
        required = [n.obj for n in surgeon.required]
        needs = [(n.obj, n.mode.value) for n in surgeon.required]
        gates = {n.obj: n.gated_by for n in surgeon.required}
        early = [
            d.object for d in env.deliveries if not all(surgeon.gate_done(g) for g in gates.get(d.object, ()))
        ]
        stopped = 0.0 < self.cfg.max_sim_s < budget and env.time >= self.cfg.max_sim_s
        failure = trial_failure(needs, env.deliveries, early, fell, budget,
                                self.cfg.max_sim_s if stopped else None)  # fmt: skip
        l2 = self.safety.l2
        counts = {layer.name: 0 for layer in Layer}
        for record in self.safety.log.records:
            counts[record.layer.name] += 1
        return DeploymentResult(
            cfg=self.cfg, procedure=self.procedure, required=required,
            deliveries=[(d.object, d.mode, d.time) for d in env.deliveries], success=not failure,
            failure=failure, sim_time_s=env.time, wall_time_s=time.perf_counter() - wall, budget_s=budget,
            fell=fell, aborted=getattr(state, "aborted", None), timeline=list(self.executor.timeline),
            updates=updates, planning=planning, interventions=counts, latches=list(self.safety.latches),
            utterances=list(surgeon.utterances), cycles=cycles,
            l2_modes=list(l2.decisions) if l2 else [], l2_assessments=l2.sample.assessments if l2 else 0,
            l2_not_nominal_ticks=l2.sample.not_nominal_ticks if l2 else 0,
            perception_agreement=dict(getattr(self.perception, "agreement", {})),
            perception_update_ms=list(getattr(self.perception, "update_ms", [])),
        )  # fmt: skip
