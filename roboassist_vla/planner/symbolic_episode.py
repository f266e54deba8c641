"""Fast symbolic episode simulator (no physics) and the paper's planning metrics.

A simulated surgeon runs a procedure from the workflow file; the robot's skills succeed with
per-skill rates and take sampled durations; evidence is noisy. One episode exercises one method
(RoboAssist, FullReplan, Reactive, FSM — anything with ``initial_state``/``step``) through the
same executor interface the real runtime uses. All episode-level randomness (stage durations and
overruns, which evidence is missed and how late it arrives, false detections and their
corrections, the request-order update, scene disturbances) is drawn from the seed up front, so
every method faces the same episode for the same seed; skill outcomes come from a second stream
seeded the same way.

Skills: by default each succeeds with a built-in rate and takes a duration drawn uniformly from a
built-in range (``navigate_success``, ``navigate_s``, ...; assumed, not measured). With
``calibration_path`` (a file of :mod:`roboassist_vla.planner.skill_calibration`, measured in physics)
every skill the file names is drawn from it instead — outcome, then an observed duration of that
outcome, then whether the failure latched L3, after which the robot is held (no motion permitted)
until the budget ends, as in a deployment without an operator reset; skills it does not name keep
the built-in values and are listed in ``EpisodeResult.uncalibrated_skills``.

Surgeon: stage k lasts d_k ~ U(duration_s) (with probability ``p_overrun`` it overruns by a
fraction of its maximum); at its completion the surgeon says so (voice, probability ``p_voice``)
and the event detector may see it (``p_visual``), each after a random delay; a false detection
(``p_false_positive``) fires before completion and is contradicted shortly after. The next stage
starts once all needs of the current stage are delivered; while waiting, the surgeon explicitly
confirms readiness every ``confirm_after_s``. One request-order update, at a time drawn uniformly
in ``update_window`` (default 10-70 %) of the nominal procedure, permutes a run of 2-3 undelivered
needs of one stage (the current or a later one, uniformly among all such runs; with
``update_target="later"`` never the next delivery). ``needs``/``needs_draw`` restrict a trial to
some of the procedure's deliveries. The named scenarios of the paper's experiment families
(single-object, multi-object, request-order) are in :mod:`roboassist_vla.planner.scenarios`.

Metrics (as the paper defines them):

* success — every required delivery completed in the required (post-update) order within the
  task budget, with no unplanned assistance (a delivery whose gating events had not truly
  happened, or of an object that is not required);
* replanning latency — from accepting the request update to committing the revised queue:
  measured wall-clock planner time, and the time the runtime waits under the explicit latency
  model (:class:`~roboassist_vla.planner.latency_model.LLMLatencyModel`: per call
  ``attempts·overhead + input/prefill_rate + output/decode_rate``, plus any interrupt wait);
* post-update tokens — planning input + output tokens from the update to the end of the trial
  (every token sent counts; the part of the input a prefix-caching server would serve from its
  cache is reported separately as ``post_update_uncached_tokens``).
"""

from __future__ import annotations

import heapq
import random
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Protocol

from roboassist_vla.planner.evidence import EvidenceEvent, ExplicitConfirmation, VisualEvent, VoiceUtterance
from roboassist_vla.planner.history import PlanningCall
from roboassist_vla.planner.human_track import Channel
from roboassist_vla.planner.latency_model import LLMLatencyModel
from roboassist_vla.planner.memory import OrderUpdate, RequestUpdate
from roboassist_vla.planner.observations import (
    Dispatch,
    ExecutorCommand,
    Interrupt,
    Observations,
    TaskFeedback,
)
from roboassist_vla.planner.robot_task import RobotTask, TaskStatus
from roboassist_vla.planner.skill_calibration import SkillCalibration, SkillDraw, cached_skill_calibration
from roboassist_vla.planner.utterance_generator import Intent, surgeon_utterance
from roboassist_vla.planner.vocabulary import HANDOVER_SLOTS, HANDS, LOCATIONS, STANDBY, STERILE_TABLE
from roboassist_vla.planner.workflow_knowledge import (
    DeliveryMode,
    NeedSpec,
    NodeSpec,
    Procedure,
    WorkflowKnowledge,
)
from roboassist_vla.planner.world_state import WorldState


class Method(Protocol):
    method: str

    def initial_state(self, world: WorldState, time: float = 0.0) -> Any: ...

    def step(self, state: Any, obs: Observations) -> Any: ...


NEEDS_DRAWS = ("first", "window")
UPDATE_TARGETS = ("any", "later")
BUDGET_RULES = ("surgeon", "nominal")


@dataclass(frozen=True)
class SymbolicEpisodeConfig:
    """Episode generator settings (draccus-compatible)."""

    #: Procedure to run; empty ⇒ drawn from the workflow file by the seed.
    procedure_id: str = ""
    order_update: bool = True
    p_voice: float = 0.75
    p_visual: float = 0.7
    voice_delay_s: tuple[float, float] = (0.3, 1.5)
    visual_delay_s: tuple[float, float] = (0.5, 2.5)
    p_false_positive: float = 0.12
    contradiction_delay_s: tuple[float, float] = (1.0, 3.0)
    p_overrun: float = 0.2
    overrun_fraction: tuple[float, float] = (0.2, 0.8)
    confirm_after_s: float = 8.0
    #: The surgeon speaks seeded paraphrases (``utterance_generator``): confirmations, retractions
    #: of false confirmations, and chatter; ``False`` ⇒ only the workflow file's first phrases.
    paraphrase: bool = True
    #: Per stage, probability of one distractor utterance before completion: a question, a hedge
    #: or a "still going" statement about the stage's node (none of them confirms it).
    p_chatter: float = 0.5
    p_relocation: float = 0.2
    #: Where the robot's base starts (a location of the vocabulary).
    robot_start: str = STANDBY
    navigate_success: float = 0.995
    grasp_success: float = 0.95
    place_success: float = 0.98
    handover_success: float = 0.96
    navigate_s: tuple[float, float] = (4.0, 8.0)
    grasp_s: tuple[float, float] = (4.0, 7.0)
    place_s: tuple[float, float] = (3.0, 5.0)
    handover_s: tuple[float, float] = (3.0, 5.0)
    #: Task budget = the surgeon's own time (Σ over stages of max(drawn duration, nominal maximum)
    #: + the wait until the completion is observable: the first evidence delay, or the explicit
    #: confirmation) + this many seconds per need for the robot.
    budget_per_need_s: float = 15.0
    #: ``surgeon``: the budget above; ``nominal``: Σ over stages of the nominal maximum duration +
    #: ``budget_per_need_s`` per need (the deployment runtime's budget, for runs that replicate it).
    budget_rule: str = "surgeon"
    #: A skill calibration file measured in physics (``planner/skill_calibration.py``); None ⇒ the
    #: built-in skill rates and durations above.
    calibration_path: Path | None = None
    tick_s: float = 2.0
    #: Time for the executor to bring an interrupted skill to a safe stop and report the state.
    interrupt_report_s: float = 0.3
    #: Time the runtime waits for each planning call (explicit model; see ``latency_model``).
    latency: LLMLatencyModel = field(default_factory=LLMLatencyModel)
    #: Deliveries per trial: 0 ⇒ every need of the procedure; n ⇒ n needs chosen by ``needs_draw``.
    needs: int = 0
    #: ``first``: the procedure's first ``needs`` needs; ``window``: a run of ``needs`` consecutive
    #: needs starting at a need drawn by the seed (diverse objects across trials).
    needs_draw: str = "first"
    #: The request-order update is issued at a time drawn uniformly in this fraction of the
    #: procedure's nominal duration (Σ expected stage durations).
    update_window: tuple[float, float] = (0.1, 0.7)
    #: Which deliveries an update may reorder: ``any`` — a run of 2-3 undelivered needs of one stage
    #: (possibly starting with the next delivery); ``later`` — the same, but never the next
    #: delivery (the one the robot is serving): the surgeon re-orders what comes after it.
    update_target: str = "any"
    #: Stages an update may reorder, counted from the surgeon's current one: 0 ⇒ the current or any
    #: later stage; 2 ⇒ the current or the next stage (the paper's request-order trials).
    update_stages: int = 0

    def __post_init__(self) -> None:
        if self.needs < 0:
            raise ValueError(f"needs={self.needs} must be ≥ 0")
        if self.update_stages < 0:
            raise ValueError(f"update_stages={self.update_stages} must be ≥ 0")
        if self.needs_draw not in NEEDS_DRAWS:
            raise ValueError(f"needs_draw={self.needs_draw!r} must be one of {list(NEEDS_DRAWS)}")
        if self.update_target not in UPDATE_TARGETS:
            raise ValueError(f"update_target={self.update_target!r} must be one of {list(UPDATE_TARGETS)}")
        if self.robot_start not in LOCATIONS:
            raise ValueError(f"robot_start={self.robot_start!r} must be one of {list(LOCATIONS)}")
        if self.budget_rule not in BUDGET_RULES:
            raise ValueError(f"budget_rule={self.budget_rule!r} must be one of {list(BUDGET_RULES)}")
        self.calibration()  # a bad file fails here, naming its field, not in the first episode
        lo, hi = self.update_window
        if not 0 <= lo <= hi:
            raise ValueError(f"update_window={self.update_window} must satisfy 0 ≤ low ≤ high")

    def planning_time(self, call: PlanningCall) -> float:
        """Seconds the runtime waits for ``call`` under ``latency``."""
        return self.latency.call_time(call)

    def calibration(self) -> SkillCalibration | None:
        """The skill calibration of ``calibration_path`` (read once per file version), or None."""
        return cached_skill_calibration(self.calibration_path) if self.calibration_path else None

    def skill_model(self, skill: str) -> tuple[float, tuple[float, float]]:
        kind = "grasp" if skill.startswith("grasp_") else skill
        table = {
            "navigate": (self.navigate_success, self.navigate_s),
            "retreat": (self.navigate_success, self.navigate_s),
            "grasp": (self.grasp_success, self.grasp_s),
            "place": (self.place_success, self.place_s),
            "handover": (self.handover_success, self.handover_s),
        }
        return table.get(kind, (1.0, (1.0, 1.0)))


@dataclass(frozen=True, slots=True)
class StagePlan:
    """Pre-drawn randomness of one stage."""

    duration: float
    voice_delay: float | None
    visual_delay: float | None
    false_positive_at: float | None
    contradiction_delay: float
    #: What the surgeon says at completion, in a false confirmation, and to retract it.
    confirm_text: str = ""
    false_text: str = ""
    retract_text: str = ""
    #: Distractor utterances: (seconds after the stage start, text).
    chatter: tuple[tuple[float, str], ...] = ()


@dataclass(frozen=True, slots=True)
class EpisodeSpec:
    seed: int
    procedure: Procedure
    stages: tuple[StagePlan, ...]
    budget_s: float
    update_at: float | None
    update_rng_seed: int
    relocation_at: float | None
    relocation_pick: float


@dataclass(frozen=True, slots=True)
class EpisodeResult:
    seed: int
    method: str
    procedure: str
    success: bool
    failure: str
    end_time: float
    budget_s: float
    deliveries: tuple[str, ...]
    update_time: float | None
    update_latency_s: float | None
    update_latency_model_s: float | None
    post_update_tokens: int
    post_update_calls: int
    post_update_regenerated: int
    planning_calls: tuple[PlanningCall, ...] = ()
    #: ``post_update_tokens`` minus the input served from the prompt cache (reported beside it).
    post_update_uncached_tokens: int = 0
    #: With a calibration file: the dispatched skills it does not name (drawn from the built-ins).
    uncalibrated_skills: tuple[str, ...] = ()
    #: With a calibration file: when a failed try latched L3 and the robot was held from then on.
    held_since: float | None = None
    #: Every try the executor ran: (skill, "completed" | "failed" | "canceled", start s, end s).
    skill_tries: tuple[tuple[str, str, float, float], ...] = ()


def trial_procedure(procedure: Procedure, config: SymbolicEpisodeConfig, rng: random.Random) -> Procedure:
    """The procedure restricted to the trial's deliveries (``config.needs``/``needs_draw``).

    The surgeon still performs every stage up to the last kept need (their durations, evidence and
    gates are unchanged); stages after it are dropped, so the trial ends with its last delivery.
    Draws from ``rng`` only when ``needs_draw == "window"``.
    """
    needs = procedure.needs
    if config.needs == 0 or config.needs >= len(needs):
        return procedure
    start = rng.randrange(len(needs) - config.needs + 1) if config.needs_draw == "window" else 0
    kept = {n.need_id for n in needs[start : start + config.needs]}
    last = max(n.stage_index for n in needs if n.need_id in kept)
    stages = tuple(
        replace(stage, needs=tuple(n for n in stage.needs if n.need_id in kept))
        for stage in procedure.stages[: last + 1]
    )
    return replace(procedure, stages=stages)


def draw_episode(seed: int, config: SymbolicEpisodeConfig, workflow: WorkflowKnowledge) -> EpisodeSpec:
    """All episode-level randomness for ``seed`` (identical for every method)."""
    rng = random.Random(f"episode-{seed}")
    procedure = (
        workflow.procedure(config.procedure_id) if config.procedure_id else rng.choice(workflow.procedures)
    )
    procedure = trial_procedure(procedure, config, rng)
    # A separate stream for the words, so the timing draws are the same with or without paraphrases.
    speech = random.Random(f"speech-{seed}")
    stages = []
    for spec in procedure.stages:
        lo, hi = spec.duration_s
        d = rng.uniform(lo, hi)
        if rng.random() < config.p_overrun:
            d += hi * rng.uniform(*config.overrun_fraction)
        voice = rng.uniform(*config.voice_delay_s) if rng.random() < config.p_voice else None
        visual = rng.uniform(*config.visual_delay_s) if rng.random() < config.p_visual else None
        fp = d * rng.uniform(0.4, 0.85) if rng.random() < config.p_false_positive else None
        stages.append(
            _speech(
                StagePlan(d, voice, visual, fp, rng.uniform(*config.contradiction_delay_s)),
                spec.completion,
                config,
                speech,
            )
        )
    nominal = sum(s.expected_duration_s for s in procedure.stages)
    update_at = rng.uniform(*config.update_window) * nominal if config.order_update else None
    robot_time = config.budget_per_need_s * len(procedure.needs)
    if config.budget_rule == "nominal":
        budget = sum(s.duration_s[1] for s in procedure.stages) + robot_time
    else:
        budget = surgeon_time(stages, procedure, config) + robot_time
    reloc = rng.uniform(0.1, 0.6) * budget if rng.random() < config.p_relocation else None
    return EpisodeSpec(
        seed,
        procedure,
        tuple(stages),
        budget,
        update_at,
        rng.randrange(2**31),
        reloc,
        rng.random(),
    )


def surgeon_time(stages: list[StagePlan], procedure: Procedure, config: SymbolicEpisodeConfig) -> float:
    """Seconds the surgeon's own work takes in an episode, whatever the robot does.

    Per stage: its drawn duration (overruns included) but at least its nominal maximum, plus the
    time until its completion is observable (the earlier of the voice and visual evidence, or the
    explicit confirmation when both are missed). The task budget is never shorter, so no episode
    is lost before the robot acted.
    """
    total = 0.0
    for plan, spec in zip(stages, procedure.stages, strict=True):
        delays = [d for d in (plan.voice_delay, plan.visual_delay) if d is not None]
        total += max(plan.duration, spec.duration_s[1]) + (min(delays) if delays else config.confirm_after_s)
    return total


def _speech(plan: StagePlan, node: NodeSpec, config: SymbolicEpisodeConfig, rng: random.Random) -> StagePlan:
    """``plan`` with the stage's utterances drawn from ``rng``."""
    if not config.paraphrase:
        contra = node.voice_contradict[0] if node.voice_contradict else ""
        return replace(plan, confirm_text=node.voice_confirm[0], false_text=node.voice_confirm[0],
                       retract_text=contra)  # fmt: skip
    chatter: tuple[tuple[float, str], ...] = ()
    if rng.random() < config.p_chatter:
        intent = rng.choice((Intent.QUESTION, Intent.HEDGE, Intent.PROGRESS))
        chatter = ((plan.duration * rng.uniform(0.2, 0.9), surgeon_utterance(node, intent, rng)),)
    retract = rng.choice((Intent.DENY, Intent.RETRACT, Intent.BARE_DENY))
    return replace(
        plan,
        confirm_text=surgeon_utterance(node, Intent.CONFIRM, rng),
        false_text=surgeon_utterance(node, Intent.CONFIRM, rng),
        retract_text=surgeon_utterance(node, retract, rng),
        chatter=chatter,
    )


@dataclass
class _Running:
    task: RobotTask
    start: float
    end: float
    #: The calibrated try's outcome, drawn at dispatch (its duration depends on it); None ⇒ built-in.
    draw: SkillDraw | None = None


@dataclass
class _Episode:
    spec: EpisodeSpec
    config: SymbolicEpisodeConfig
    method: Method
    world: WorldState = field(init=False)
    rng: random.Random = field(init=False)
    queue: list[tuple[float, int, str, Any]] = field(default_factory=list)
    seq: int = 0
    time: float = 0.0
    stage: int = 0
    stage_done: list[bool] = field(default_factory=list)
    stage_done_at: dict[int, float] = field(default_factory=dict)
    required: list[NeedSpec] = field(default_factory=list)
    delivered: list[str] = field(default_factory=list)
    running: _Running | None = None
    evidence: list[EvidenceEvent] = field(default_factory=list)
    updates: list[RequestUpdate] = field(default_factory=list)
    feedback: list[TaskFeedback] = field(default_factory=list)
    failure: str = ""
    finished: bool = False
    update_time: float | None = None
    update_accepted: float | None = None
    update_commit: float | None = None
    update_latency: float | None = None
    calls: list[tuple[float, PlanningCall]] = field(default_factory=list)
    busy_until: float = 0.0
    calibration: SkillCalibration | None = field(init=False)
    uncalibrated: set[str] = field(default_factory=set)
    held_since: float | None = None
    tries: list[tuple[str, str, float, float]] = field(default_factory=list)

    def __post_init__(self) -> None:
        proc = self.spec.procedure
        self.world = WorldState.from_layout(self.config.robot_start, proc.initial_object_sites())
        self.rng = random.Random(f"skills-{self.spec.seed}")
        self.calibration = self.config.calibration()
        self.stage_done = [False] * len(proc.stages)
        self.required = list(proc.needs)

    # --- event queue -------------------------------------------------------------------------
    def at(self, time: float, kind: str, payload: Any = None) -> None:
        self.seq += 1
        heapq.heappush(self.queue, (time, self.seq, kind, payload))

    def start_stage(self, k: int, time: float) -> None:
        self.stage = k
        if k >= len(self.spec.procedure.stages):
            return
        plan, spec = self.spec.stages[k], self.spec.procedure.stages[k]
        node = spec.completion
        end = time + plan.duration
        self.at(end, "stage_complete", k)
        if plan.voice_delay is not None:
            self.at(
                end + plan.voice_delay, "evidence", VoiceUtterance(plan.confirm_text, end + plan.voice_delay)
            )
        for offset, text in plan.chatter:
            self.at(time + offset, "evidence", VoiceUtterance(text, time + offset))
        if plan.visual_delay is not None:
            t = end + plan.visual_delay
            self.at(t, "evidence", VisualEvent(node.visual_event, True, t))
        if plan.false_positive_at is not None:
            t = time + plan.false_positive_at
            t2 = t + plan.contradiction_delay
            if Channel.VISUAL in node.channels:
                self.at(t, "evidence", VisualEvent(node.visual_event, True, t))
                self.at(t2, "evidence", VisualEvent(node.visual_event, False, t2))
            else:
                self.at(t, "evidence", VoiceUtterance(plan.false_text, t))
                self.at(t2, "evidence", VoiceUtterance(plan.retract_text, t2))

    # --- ground-truth surgeon ----------------------------------------------------------------
    def needs_of(self, k: int) -> list[NeedSpec]:
        return [n for n in self.required if n.stage_index == k]

    def maybe_advance(self) -> None:
        k = self.stage
        if (
            k < len(self.stage_done)
            and self.stage_done[k]
            and all(n.need_id in self.delivered for n in self.needs_of(k))
        ):
            self.start_stage(k + 1, self.time)
        if len(self.delivered) == len(self.required):
            self.finished = True

    def on_order_update(self) -> None:
        # The update permutes a run of 2-3 undelivered needs of one stage (the current one or a later
        # one), drawn uniformly among all such runs. It stays within one stage: every permutation of a stage's
        # needs is feasible (their gates are this or earlier stages' events), whereas moving a later
        # stage's need ahead of an earlier one could deadlock the surgeon. With ``update_target ==
        # "later"`` the next delivery is kept in place and only what follows it is reordered.
        undelivered = [n for n in self.required if n.need_id not in self.delivered]
        n_stages = len(self.spec.procedure.stages)
        if self.config.update_stages:
            n_stages = min(n_stages, self.stage + self.config.update_stages)
        new = permute_order(self.required, undelivered, self.stage, n_stages,
                            self.config.update_target == "later", self.spec.update_rng_seed)  # fmt: skip
        if new is None:
            return
        self.update_time = self.time
        self.updates.append(OrderUpdate(tuple(n.obj for n in new), self.time))

    def relocate(self) -> None:
        held = {self.world.held_by(h) for h in HANDS}
        movable = [n.obj for n in self.required if n.need_id not in self.delivered and n.obj not in held]
        if not movable:
            return
        obj = movable[int(self.spec.relocation_pick * len(movable))]
        site = self.world.site_of(obj)
        free = self.world.free_slots()
        target = STERILE_TABLE if site in HANDOVER_SLOTS else (free[-1] if free else None)
        if site is None or target is None:
            return
        self.world = self.world.moved(obj, target)

    def explicit_confirmations(self) -> None:
        k = self.stage
        if (
            k < len(self.stage_done)
            and self.stage_done[k]
            and self.time - self.stage_done_at[k] >= self.config.confirm_after_s
        ):
            waiting = [n for n in self.needs_of(k) if n.need_id not in self.delivered]
            if waiting:
                node = self.spec.procedure.stages[k].completion.node_id
                self.evidence.append(ExplicitConfirmation(node, True, self.time))
                self.stage_done_at[k] = self.time

    # --- executor ----------------------------------------------------------------------------
    def dispatch(self, task: RobotTask) -> None:
        if self.running is not None:
            self.feedback.append(TaskFeedback(task.task_id, TaskStatus.FAILED, self.world, "executor busy"))
            return
        if self.world.unmet(task.precondition):
            self.feedback.append(
                TaskFeedback(task.task_id, TaskStatus.FAILED, self.world, "precondition failed")
            )
            return
        stats = self.calibration.skills.get(task.skill) if self.calibration else None
        if stats is not None:
            draw: SkillDraw | None = stats.draw(self.rng)
            end = self.time + draw.duration_s
        else:
            if self.calibration is not None:
                self.uncalibrated.add(task.skill)
            _, (lo, hi) = self.config.skill_model(task.skill)
            draw, end = None, self.time + self.rng.uniform(lo, hi)
        self.running = _Running(task, self.time, end, draw)
        self.at(end, "task_done", task.task_id)

    def interrupt(self, task_id: str) -> None:
        run = self.running
        if run is None or run.task.task_id != task_id:
            return
        progress = (self.time - run.start) / max(run.end - run.start, 1e-9)
        if run.task.skill in ("navigate", "retreat") and progress >= 0.5:
            self.world = self.world.apply(run.task.effect)
        self.running = None
        self.tries.append((run.task.skill, TaskStatus.CANCELED.value, run.start, self.time))
        # The executor brings the skill to a safe stop and reports the resulting state shortly after.
        self.at(
            self.time + self.config.interrupt_report_s,
            "report",
            TaskFeedback(task_id, TaskStatus.CANCELED, self.world, "interrupted"),
        )

    def complete(self, task_id: str) -> None:
        run = self.running
        if run is None or run.task.task_id != task_id:
            return
        self.running = None
        task = run.task
        status, reason = self.outcome(run)
        self.tries.append((task.skill, status.value, run.start, self.time))
        if status is TaskStatus.FAILED:
            self.feedback.append(TaskFeedback(task_id, status, self.world, reason))
            return
        self.world = self.world.apply(task.effect)
        self.feedback.append(TaskFeedback(task_id, TaskStatus.COMPLETED, self.world))
        if task.skill == "handover" or (task.skill == "place" and str(task.param("site")) in HANDOVER_SLOTS):
            self.on_delivery(str(task.param("object")), task.skill)

    def outcome(self, run: _Running) -> tuple[TaskStatus, str]:
        """A finished try's outcome: the scene may have changed under it, else the calibrated draw
        made at dispatch (a latch holds the robot from now on), else the built-in success rate."""
        if self.world.unmet(run.task.precondition):
            return TaskStatus.FAILED, "scene changed"
        if run.draw is not None:
            if run.draw.success:
                return TaskStatus.COMPLETED, ""
            if run.draw.halted:
                self.held_since = self.time
                return TaskStatus.FAILED, "safety: L3 latched"
            return TaskStatus.FAILED, "skill failed"
        success, _ = self.config.skill_model(run.task.skill)
        if self.rng.random() >= success:
            return TaskStatus.FAILED, "skill failed"
        return TaskStatus.COMPLETED, ""

    def on_delivery(self, obj: str, skill: str) -> None:
        need = next((n for n in self.required if n.obj == obj), None)
        if need is None:
            if skill == "handover":
                self.fail(f"unplanned assistance: {obj} is not required")
            return
        expected = DeliveryMode.HANDOVER if skill == "handover" else DeliveryMode.PLACE
        if need.mode is not expected:
            if skill == "handover":
                self.fail(f"unplanned assistance: {obj} handed over instead of placed")
            return
        stage_of = {s.completion.node_id: k for k, s in enumerate(self.spec.procedure.stages)}
        if not all(self.stage_done[stage_of[g]] for g in need.gated_by):
            self.fail(f"unplanned assistance: {obj} delivered before {', '.join(need.gated_by)}")
            return
        nxt = next(n for n in self.required if n.need_id not in self.delivered)
        if nxt.need_id != need.need_id:
            self.fail(f"order violated: {obj} delivered before {nxt.obj}")
            return
        self.delivered.append(need.need_id)
        self.maybe_advance()

    def fail(self, reason: str) -> None:
        if not self.failure:
            self.failure = reason
        self.finished = True

    # --- agent -------------------------------------------------------------------------------
    def agent_step(self, state: Any) -> Any:
        obs = Observations(
            self.time,
            tuple(self.evidence),
            tuple(self.updates),
            tuple(self.feedback),
            self.world,
            executor_idle=self.running is None,
            motion_permitted=self.held_since is None,
        )
        if self.updates and self.update_accepted is None:
            self.update_accepted = self.time
        self.evidence, self.updates, self.feedback = [], [], []
        result = self.method.step(state, obs)
        delay = 0.0
        for call in result.planning:
            self.calls.append((self.time, call))
            delay += self.config.planning_time(call)
        if result.planning and self.update_accepted is not None and self.update_commit is None:
            self.update_commit = self.time + delay
            self.update_latency = sum(c.latency_s for c in result.planning)
        if delay > 0:
            self.busy_until = self.time + delay
            self.at(self.busy_until, "commands", result.commands)
        else:
            self.apply(result.commands)
        return result.state

    def apply(self, commands: tuple[ExecutorCommand, ...]) -> None:
        for cmd in commands:
            if isinstance(cmd, Dispatch):
                self.dispatch(cmd.task)
            elif isinstance(cmd, Interrupt):
                self.interrupt(cmd.task_id)

    def run(self) -> EpisodeResult:
        state = self.method.initial_state(self.world, 0.0)
        self.start_stage(0, 0.0)
        if self.spec.relocation_at is not None:
            self.at(self.spec.relocation_at, "relocate")
        if self.spec.update_at is not None:
            self.at(self.spec.update_at, "order_update")
        t = 0.0
        while t <= self.spec.budget_s:
            self.at(t, "tick")
            t += self.config.tick_s
        state = self.agent_step(state)
        while self.queue and not self.finished:
            time, _, kind, payload = heapq.heappop(self.queue)
            if time > self.spec.budget_s:
                break
            self.time = time
            if kind == "stage_complete":
                self.stage_done[payload] = True
                self.stage_done_at[payload] = time
                self.maybe_advance()
            elif kind == "evidence":
                self.evidence.append(payload)
            elif kind == "order_update":
                self.on_order_update()
            elif kind == "relocate":
                self.relocate()
            elif kind == "task_done":
                self.complete(payload)
            elif kind == "report":
                self.feedback.append(payload)
            elif kind == "commands":
                self.apply(payload)
            elif kind == "tick":
                self.explicit_confirmations()
            if self.finished:
                break
            if time >= self.busy_until:
                state = self.agent_step(state)
        return self.result(state)

    def result(self, state: Any) -> EpisodeResult:
        success = not self.failure and len(self.delivered) == len(self.required)
        failure = self.failure or (
            "" if success else f"budget exceeded ({len(self.delivered)}/{len(self.required)})"
        )
        aborted = getattr(state, "aborted", None)
        if aborted and not success:
            failure = f"{failure}; agent aborted: {aborted}"
        if self.held_since is not None and not success:
            failure = f"{failure}; robot held by an L3 latch since {self.held_since:.1f} s"
        post = [c for t, c in self.calls if self.update_accepted is not None and t >= self.update_accepted]
        model_latency = None
        if self.update_commit is not None and self.update_accepted is not None:
            model_latency = self.update_commit - self.update_accepted
        return EpisodeResult(
            self.spec.seed,
            self.method.method,
            self.spec.procedure.procedure_id,
            success,
            failure,
            self.time,
            self.spec.budget_s,
            tuple(self.delivered),
            self.update_time,
            self.update_latency,
            model_latency,
            sum(c.tokens for c in post),
            len(post),
            sum(c.regenerated for c in post),
            tuple(c for _, c in self.calls),
            sum(c.uncached_tokens for c in post),
            tuple(sorted(self.uncalibrated)),
            self.held_since,
            tuple(self.tries),
        )


def run_episode(
    method: Method,
    seed: int,
    config: SymbolicEpisodeConfig | None = None,
    workflow: WorkflowKnowledge | None = None,
) -> EpisodeResult:
    """Run ``method`` on the symbolic episode drawn for ``seed``."""
    from roboassist_vla.planner.workflow_knowledge import default_workflow

    config = config or SymbolicEpisodeConfig()
    spec = draw_episode(seed, config, workflow or default_workflow())
    return _Episode(spec, config, method).run()


def permute_order(
    required: list[NeedSpec],
    undelivered: list[NeedSpec],
    first_stage: int,
    n_stages: int,
    keep_next: bool,
    seed: int,
) -> list[NeedSpec] | None:
    """The request-order update: a run of 2-3 undelivered needs of one stage (``first_stage`` or a
    later one) drawn uniformly among all such runs and permuted, written into ``required`` in place.

    ``keep_next`` keeps the next delivery in place. Returns the run's new order, or None when no
    stage has two undelivered needs left.
    """
    fixed = {undelivered[0].need_id} if undelivered and keep_next else set()
    runs: list[list[NeedSpec]] = []
    for stage in range(first_stage, n_stages):
        open_needs = [n for n in undelivered if n.stage_index == stage and n.need_id not in fixed]
        for length in (2, 3):
            runs += [open_needs[i : i + length] for i in range(len(open_needs) - length + 1)]
    if not runs:
        return None
    rng = random.Random(seed)
    chunk = rng.choice(runs)
    new = chunk[:]
    while new == chunk:
        rng.shuffle(new)
    slots = [required.index(n) for n in chunk]
    for slot, need in zip(slots, new, strict=True):
        required[slot] = need
    return new
