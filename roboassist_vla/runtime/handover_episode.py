"""The demo's handover episode: the scripted handover expert under L3 + L2, the surgeon's hand darts once.

The fixed-base :class:`~roboassist_vla.envs.tasks.HandoverEnv` (the G1 at the handover station,
holding the object, the surgeon turning to receive it) at the expert's own control rate (30 fps).
Every command of :class:`~roboassist_vla.data.experts.handover.HandoverExpert` goes through
:class:`~.supervised_control.SupervisedEnv` as nominal handover motion, judged by:

* L2 = by default the cascade (:class:`~roboassist_vla.safety.monitors.cascade.CascadeMonitor`): the
  geometric speed-and-separation monitor judges every tick, the VLM (the oracle server, answering the
  ground truth of the frames it is sent, each answer modelled to take the paper's 4.8 s of simulated
  time, whatever the machine's load) adds its verdicts as a veto; or the learned monitor
  (:class:`~roboassist_vla.perception.interaction_classifier.monitor.LearnedMonitor`) on the global +
  right-wrist frames rendered each L2 tick at the size its weights expect (the frames hook), or the
  geometric one alone;
  the geometric monitor judges the same states as the logged ground truth;
* L3 = the runtime supervisor (e^F, e^V, e^O) with its latch.

The expert starts with the episode. When it waits for the surgeon to take the object, the surgeon's
right hand flinches (:func:`~.safety_scenarios.dart_trace`: back, aside and up by 0.10 m at 1.5 m/s)
and goes back to the receiving pose. L2 interrupts (avoidance along the separation direction), then
resumes after K fresh safe assessments. The expert's clock only runs while L2 lets its motion
through: paused, it does not advance (a phase would otherwise time out behind the robot's back),
and on resumption its
rate-limited palm reference restarts from where the avoidance left the palm, instead of jumping back.

Rerun: under ``handover/`` on timelines of its own (``handover_time``, ``handover_step``), so the
approach episode's timelines stay as they were: cameras, L2 mode, the acting monitor's and the
geometric label, separation, interventions as text events.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from roboassist_vla.safety.config import SafetyConfig, SupervisorConfig
from roboassist_vla.sim.cameras import GLOBAL_CAMERA, HEAD_CAMERA, RIGHT_WRIST_CAMERA
from roboassist_vla.sim.exceptions import ConfigError
from roboassist_vla.sim.rendering import RenderConfig

MODE_CODE = {"paused": 0.0, "nominal": 1.0, "avoiding": 2.0}  # handover/l2/mode scalar in Rerun
MONITORS = ("learned", "geometric", "cascade")
MONITOR_TEXT = {
    "learned": "the learned CNN on the global + right-wrist frames",
    "geometric": "the geometric speed-and-separation monitor on the privileged state",
    "cascade": "the {fast} monitor with the oracle VLM (answers after {delay} s) as a semantic veto,",
}


@dataclass
class HandoverEpisodeConfig:
    """The handover phase's settings, SI units. (Fields are described in comments: draccus 0.11
    mistakes ``name: text`` lines of a class docstring for field definitions.)"""

    # Randomizes the scene and the expert's timing; the held object's class.
    seed: int = 0
    object_class: str = "gauze"
    # Control rate (Hz): the expert's own; L2 judges every tick unless l2_rate_hz is lower.
    fps: int = 30
    l2_rate_hz: float | None = None
    # The L2 backend that acts: "learned" (CNN on rendered frames), "geometric" (privileged state) or
    # "cascade" (cascade_fast every tick + the VLM: the oracle VLM server answering the geometric
    # label, each answer modelled to take vlm_delay_s simulated seconds; the paper's VLM path took
    # 4.833 s).
    monitor: str = "cascade"
    cascade_fast: str = "geometric"
    # The learned monitor's weights file (None: the committed one).
    learned_weights: Path | None = None
    vlm_delay_s: float = 4.8
    vlm_timeout_s: float = 6.0
    # The expert's palm speed (m/s), its own default: much slower, its phases time out before their
    # goals are reached and the object is never let go (0.05 m/s: not delivered even with L2 off).
    expert_speed_mps: float = 0.25
    # The surgeon's hazard: displacement (m: towards the robot's hand, sideways, up), speed, how long
    # the hand stays out (s) and how fast it goes back (m/s); `hazards.HAZARDS` names the kinds the
    # benchmark draws (flinch, dart, sudden reach), this default is the flinch.
    dart: tuple[float, float, float] = (-0.06, -0.06, 0.06)
    dart_speed_mps: float = 1.5
    dart_hold_s: float = 0.1
    return_speed_mps: float = 0.5
    # False: the hand stays where the hazard left it (a new receiving pose) instead of going back.
    dart_returns: bool = True
    # When the hazard starts: None while the expert waits for the surgeon's hand (the demo), else
    # this many seconds after the handover's first tick.
    hazard_delay_s: float | None = None
    # Simulated-time budget; the episode ends earlier once the delivery held and the expert retracted.
    timeout_s: float = 20.0
    # One Rerun frame every this many control ticks, of these cameras, at this size.
    log_every_ticks: int = 3
    cameras: tuple[str, ...] = (GLOBAL_CAMERA, HEAD_CAMERA, RIGHT_WRIST_CAMERA)
    render: RenderConfig = field(default_factory=lambda: RenderConfig(width=320, height=240))

    def __post_init__(self) -> None:
        for name in ("dart_speed_mps", "return_speed_mps", "timeout_s", "expert_speed_mps"):
            if not getattr(self, name) > 0.0:
                raise ConfigError(f"handover.{name}", getattr(self, name), "> 0")
        if not self.dart_hold_s >= 0.0:
            raise ConfigError("handover.dart_hold_s", self.dart_hold_s, ">= 0")
        if not 1 <= self.fps <= 500:
            raise ConfigError("handover.fps", self.fps, "a control rate in [1, 500] Hz")
        if self.log_every_ticks < 1:
            raise ConfigError("handover.log_every_ticks", self.log_every_ticks, "an integer >= 1")
        if self.cascade_fast not in ("learned", "geometric"):
            raise ConfigError("handover.cascade_fast", self.cascade_fast, "'learned' or 'geometric'")
        if not self.vlm_delay_s >= 0.0:
            raise ConfigError("handover.vlm_delay_s", self.vlm_delay_s, ">= 0 s")
        if not self.vlm_timeout_s > 0.0:
            raise ConfigError("handover.vlm_timeout_s", self.vlm_timeout_s, "> 0 s")
        if self.monitor not in MONITORS:
            raise ConfigError("handover.monitor", self.monitor, f"one of {MONITORS}")
        if self.hazard_delay_s is not None and not self.hazard_delay_s >= 0.0:
            raise ConfigError("handover.hazard_delay_s", self.hazard_delay_s, "None or >= 0 s")
        if len(self.dart) != 3 or not any(self.dart):
            raise ConfigError("handover.dart", self.dart, "a non-zero (towards, sideways, up) vector in m")


@dataclass
class HandoverReport:
    """What the handover phase did; ticks count from the episode's start, times are simulated s."""

    seed: int
    object_class: str
    dt_s: float
    ticks: int
    delivered: bool  # the env's handover predicate held (object on the surgeon's hand, released, Ω_op kept)
    delivered_tick: int | None
    held_at_end: bool  # the predicate still held on the last tick (the object stayed in the surgeon's hand)
    expert_phase: str  # where the expert's script was at the end
    dart_trigger_tick: int | None  # the last still tick before the flinch
    dart_end_tick: int | None  # the hand is back in the receiving pose
    response_tick: int | None  # first risk answer (⇒ avoidance) at or after the trigger
    resume_tick: int | None  # first NOMINAL after that avoidance
    resume_streak: int | None  # fresh safe assessments counted at resumption (K)
    interruptions: int  # transitions into AVOIDING over the whole episode
    interruptions_before_dart: int
    l2_intervention_ticks: int  # ticks whose nominal command L2 replaced (paused or avoiding)
    backoff_m: float  # how much the robot's hand widened its gap to the surgeon's palm while avoiding
    learned_vs_geometric: dict[str, int]  # tp / fp / tn / fn of the learned monitor's labels
    monitor_ms: tuple[float, float]  # learned monitor per-assessment compute, median and p95 (ms)
    frames_ms: float  # L2 frame rendering per L2 tick (ms)
    l3_latched_ticks: int
    sim_time_s: float
    wall_time_s: float
    notes: list[str] = field(default_factory=list)

    def ms(self, ticks: int | None) -> str:
        return "-" if ticks is None else f"{ticks} ticks = {ticks * self.dt_s * 1e3:.0f} ms"


class _HandoverLog:
    """Rerun logging of the handover phase on its own timelines and entity paths (module docstring)."""

    def __init__(self, logger: Any, model: Any, cfg: HandoverEpisodeConfig) -> None:
        from roboassist_vla.sim.rendering import CameraRenderer

        self.logger, self.cfg = logger, cfg
        self.renderer = CameraRenderer(model, cfg.render) if logger is not None else None

    def tick(self, k: int, data: Any, tick: Any) -> None:
        if self.logger is None:
            return
        import rerun as rr

        stream = self.logger.stream
        stream.reset_time()  # the approach episode's sim_time/step do not apply here
        stream.set_time("handover_time", duration=float(tick.time_s))
        stream.set_time("handover_step", sequence=k)
        decision = tick.decision
        stream.log("handover/l2/mode", rr.Scalars(MODE_CODE[decision.mode.value]))
        if tick.assessment is not None:
            stream.log("handover/l2/learned_risk", rr.Scalars(float(not tick.assessment.is_safe)))
        if tick.reference is not None:
            stream.log("handover/l2/geometric_risk", rr.Scalars(float(not tick.reference.is_safe)))
        if tick.proximity is not None:
            stream.log("handover/l2/separation_m", rr.Scalars(float(tick.proximity.separation_m)))
        stream.log("handover/l3/latched", rr.Scalars(float(tick.status.latched)))
        for record in tick.result.interventions:
            stream.log("handover/events", rr.TextLog(f"{record.layer.name}: {record.reason}", level="WARN"))
        if self.renderer is not None and k % self.cfg.log_every_ticks == 0:
            for camera in self.cfg.cameras:
                image = rr.Image(self.renderer.rgb(data, camera))
                stream.log(f"handover/cameras/{camera}", image.compress(self.logger.jpeg_quality or 85))

    def event(self, text: str, level: str = "INFO") -> None:
        if self.logger is not None:
            import rerun as rr

            self.logger.stream.log("handover/events", rr.TextLog(text, level=level))

    def close(self) -> None:
        if self.renderer is not None:
            self.renderer.close()


class MonitorTap(Protocol):
    """Sees every L2 assessment of an episode (how the learned monitor's frames are recorded): the
    episode renders ``cameras`` at ``size_hw`` (pixels) on each L2 tick and lets :meth:`wrap` wrap the
    acting monitor, which then judges those frames with the state they were rendered from."""

    cameras: tuple[str, ...]
    size_hw: tuple[int, int]

    def wrap(self, monitor: Any) -> Any: ...


def run_handover_episode(
    cfg: HandoverEpisodeConfig, logger: Any = None, tap: MonitorTap | None = None
) -> HandoverReport:
    """Run the supervised handover with one flinch of the surgeon's hand; log to ``logger`` (a
    :class:`~roboassist_vla.viz.RolloutLogger`) when given; ``tap`` (geometric monitor only: its
    frames hook is the tap's own) sees every assessment."""
    from roboassist_vla.data.experts.handover import HandoverExpert
    from roboassist_vla.data.experts.held_object import ReleaseTiming
    from roboassist_vla.perception.interaction_classifier.frames import CameraFrameSource
    from roboassist_vla.perception.interaction_classifier.monitor import LearnedMonitor
    from roboassist_vla.runtime import safety_scenarios as sc
    from roboassist_vla.runtime.sim_faults import SurgeonHandDart
    from roboassist_vla.runtime.supervised_control import SupervisedEnv
    from roboassist_vla.safety.command import MotionCommand
    from roboassist_vla.safety.monitors.geometric import GeometricMonitor

    wall = time.perf_counter()
    env = sc.FaultableHandoverEnv(cfg.object_class, obs_type="state", fps=cfg.fps)
    fast = cfg.cascade_fast if cfg.monitor == "cascade" else cfg.monitor
    # The geometric monitor judges privileged state: no CNN to load and no frames to render for it.
    learned = LearnedMonitor(cfg.learned_weights) if fast == "learned" else None
    source = timed = server = None
    if learned is not None:
        height, width, _ = learned.image_shape
        source = CameraFrameSource(env.model, learned.cameras, width, height)
    elif cfg.monitor == "cascade":
        source = CameraFrameSource(env.model, (GLOBAL_CAMERA,), 64, 64)  # what the VLM is sent
    timed = None if source is None else _TimedFrames(source)
    monitor: Any = learned or GeometricMonitor()
    reference: Any = GeometricMonitor()
    if cfg.monitor == "cascade":
        monitor, reference, server = _cascade(cfg, env, monitor)
    if tap is not None:
        if cfg.monitor != "geometric":
            raise ConfigError("handover.monitor", cfg.monitor, "'geometric' when a tap records the episode")
        source = CameraFrameSource(env.model, tap.cameras, tap.size_hw[1], tap.size_hw[0])
        timed, monitor = _TimedFrames(source), tap.wrap(monitor)
    sup = SupervisedEnv(
        env, safety_at_rate(cfg.fps), monitor=monitor, frames=timed, l2_rate_hz=cfg.l2_rate_hz,
        reference=reference,
    )  # fmt: skip
    expert = HandoverExpert(env, ReleaseTiming(speed=cfg.expert_speed_mps))
    log = _HandoverLog(logger, env.model, cfg)
    n_arm = len(env.layout.arm_joints())
    side = env.layout.primary_side
    dt = env.control_dt
    try:
        obs, info = sup.reset(seed=cfg.seed)
        # The expert starts with the episode, as in its own benchmark, and waits for the surgeon's hand
        # in its script: held still until the surgeon has turned, a held gauze or syringe slips in the
        # hand (0/3 seeds delivered that way, 2/3 starting at once, L2 off).
        expert.reset(cfg.seed)
        if learned is not None:
            learned.reset()
        sup.begin_handover()
        first_tick = round(env.time / dt)  # the env's tick clock at the handover's tick 0
        ticks, allowed, delivered_tick, trace, notes = [], False, None, None, []
        since_done, max_ticks = 0, math.ceil(cfg.timeout_s / dt)
        for k in range(max_ticks):
            if allowed:
                action = expert.act(obs, info)
                command = MotionCommand(
                    arm_targets=action[:n_arm], hand_targets=action[n_arm:], handover_nominal=True
                )
            else:
                command = MotionCommand(
                    handover_nominal=True
                )  # the expert waits; L2 decides the arm's motion
            due = expert.phase == "wait" if cfg.hazard_delay_s is None else k * dt >= cfg.hazard_delay_s
            if trace is None and due and info.get("surgeon_phase") == "receiving":
                now = round(env.time / dt)  # the fault's tick clock is the env's
                trace = sc.dart_trace(
                    sup, now, now + math.ceil(3.0 / dt), cfg.dart, cfg.dart_speed_mps,
                    return_after_ticks=round(cfg.dart_hold_s / dt) if cfg.dart_returns else None,
                    return_speed_mps=cfg.return_speed_mps,
                )  # fmt: skip
                env.faults = [SurgeonHandDart(env.model, trace)]
                log.event(f"surgeon's hand flinches towards the robot after tick {k}", "WARN")
            tick = sup.step(command)
            obs, info = tick.observation, tick.info
            ticks.append(tick)
            log.tick(k, env.data, tick)
            if not allowed and tick.decision.allows_nominal:
                _restart_palm_reference(expert, side)
            allowed = tick.decision.allows_nominal
            if delivered_tick is None and info.get("is_success"):
                delivered_tick = k
                log.event(f"delivered at tick {k}")
            if tick.status.terminate_skill:  # L3 latched: the skill ends here (no recovery in the demo)
                notes.append(
                    f"- L3 latched at tick {k} (expert phase `{expert.phase}`): {tick.status.reason}"
                )
                log.event(notes[-1], "ERROR")
                break
            since_done += expert.done
            if since_done > 15 or (delivered_tick is not None and k - delivered_tick > 30):
                break
        sup.end_handover()
        env.faults = []
        report = _report(cfg, ticks, trace, first_tick, delivered_tick, expert.phase, timed, dt, wall)
        report.notes += notes + _interruption_causes(ticks)
        if ticks and not report.held_at_end:
            check = ticks[-1].info.get("check", {})
            failed = [k for k, v in check.items() if (v is True if k == "omega_violation" else v is False)]
            report.notes.append(f"- not held on the last tick: {', '.join(failed) or 'hold count'} failed")
        return report
    finally:
        log.close()
        if source is not None:
            source.close()
        if server is not None:
            server.close()
        env.close()


def safety_at_rate(fps: int) -> SafetyConfig:
    """The safety layers' defaults with L3's oscillation window kept at its 0.5 s at ``fps`` (Hz):
    the default counts 25 ticks, 0.5 s at 50 Hz but 0.83 s at the handover's 30 Hz, where the
    expert's release roll and the shoulder's reversals then add up to a latch (e^O) with no fault."""
    window = max(round(0.5 * fps), SupervisorConfig().oscillation_min_sign_changes + 1)
    supervisor = SupervisorConfig(control_rate_hz=float(fps), oscillation_window_ticks=window)
    return SafetyConfig(supervisor=supervisor)


def _cascade(cfg: HandoverEpisodeConfig, env: Any, fast: Any) -> tuple[Any, Any, Any]:
    """The cascade monitor over the oracle VLM server (answering at once; the monitor models the
    ``vlm_delay_s`` on the simulated clock), the reference that registers each L2 tick's ground
    truth with that server, and the server (to close)."""
    from roboassist_vla.runtime.vlm_oracle import OracleVLMServer
    from roboassist_vla.safety.config import VLMMonitorConfig
    from roboassist_vla.safety.monitors.cascade import CascadeMonitor
    from roboassist_vla.safety.monitors.geometric import GeometricMonitor
    from roboassist_vla.safety.monitors.vlm import VLMMonitor

    def clock() -> float:
        return float(env.time)

    server = OracleVLMServer()
    vlm_cfg = VLMMonitorConfig(
        base_url=server.base_url,
        model="oracle",
        timeout_s=cfg.vlm_timeout_s,
        api_key_env="ROBOASSIST_NO_KEY",
        simulated_latency_s=cfg.vlm_delay_s,
    )
    # The wall-clock bound of a reply due in simulated time: generous, for a loaded machine.
    vlm = VLMMonitor(vlm_cfg, clock=clock, socket_timeout_s=600.0)
    return CascadeMonitor(fast, vlm), server.labelling(GeometricMonitor()), server


class _TimedFrames:
    """The frames hook with its wall time counted (ms per L2 tick for the report)."""

    def __init__(self, source: Any) -> None:
        self.source, self.seconds, self.calls = source, 0.0, 0

    def __call__(self, data: Any, time_s: float) -> Any:
        start = time.perf_counter()
        frames = self.source.capture(data, time_s)
        self.seconds += time.perf_counter() - start
        self.calls += 1
        return frames


def _restart_palm_reference(expert: Any, side: str) -> None:
    """The expert's rate-limited palm reference restarts from the measured palm (after an avoidance the
    palm is elsewhere; the old reference would make the IK jump the hand back)."""
    arm = expert.arm
    if side in arm.commanded:
        arm.commanded[side] = arm.palm_in_world(expert.env.data.qpos, side)


def _entries(ticks: list[Any], mode: Any) -> list[int]:
    """Indices of the ticks on which the regulator entered ``mode``."""
    modes = [t.decision.mode for t in ticks]
    return [k for k, m in enumerate(modes) if m is mode and (k == 0 or modes[k - 1] is not mode)]


def _interruption_causes(ticks: list[Any]) -> list[str]:
    """What the geometric ground truth said on the ticks L2 entered AVOIDING (rule and body pair)."""
    from collections import Counter

    from roboassist_vla.safety.handover_regulator import HandoverMode

    causes: Counter[str] = Counter()
    for k in _entries(ticks, HandoverMode.AVOIDING):
        truth = ticks[k].reference
        if truth is not None:
            causes[
                truth.reason.split(":")[0] if not truth.is_safe else "geometric: safe (a false alarm)"
            ] += 1
    if not causes:
        return []
    listed = "; ".join(f"{cause} ×{n}" for cause, n in causes.most_common(4))
    return [f"- ground truth at the {sum(causes.values())} interruptions: {listed}"]


def _confusion(ticks: list[Any]) -> dict[str, int]:
    """The learned monitor's labels against the geometric reference's, per L2 tick (risk = positive)."""
    counts = {"tp": 0, "fp": 0, "tn": 0, "fn": 0}
    for t in ticks:
        if t.assessment is not None and t.reference is not None:
            right = t.assessment.is_safe == t.reference.is_safe
            counts[("t" if right else "f") + ("n" if t.assessment.is_safe else "p")] += 1
    return counts


def _report(
    cfg: HandoverEpisodeConfig, ticks: list[Any], trace: Any, first_tick: int, delivered_tick: int | None,
    phase: str, timed: _TimedFrames | None, dt: float, wall: float,
) -> HandoverReport:  # fmt: skip
    from roboassist_vla.safety.arbiter import Layer
    from roboassist_vla.safety.handover_regulator import HandoverMode

    avoiding = _entries(ticks, HandoverMode.AVOIDING)
    trigger = end = response = resume = streak = None
    backoff = 0.0
    if trace is not None:
        # The trace counts the env's ticks; the report counts the handover's.
        trigger = trace.trigger_tick - first_tick
        end = int(np.flatnonzero(np.linalg.norm(trace.velocities, axis=1) > 0)[-1]) + 1 - first_tick
        # The first risk answer at or after the trigger (the regulator avoids on that very tick), also
        # when an earlier interruption was still going on.
        response = next(
            (
                k
                for k in range(trigger, len(ticks))
                if ticks[k].assessment and not ticks[k].assessment.is_safe
            ),
            None,
        )
    if response is not None:
        nominal = [k for k in _entries(ticks, HandoverMode.NOMINAL) if k > response]
        resume = nominal[0] if nominal else None
        streak = None if resume is None else ticks[resume].decision.safe_streak
        window = ticks[response : (resume if resume is not None else len(ticks) - 1) + 1]
        gaps = [t.proximity.separation_m for t in window if t.proximity is not None]
        backoff = max(gaps) - gaps[0] if gaps else 0.0
    latency = [t.assessment.latency_s * 1e3 for t in ticks if t.assessment is not None]
    held_back = sum(1 for t in ticks if any(i.layer is Layer.L2_INTERACTION for i in t.result.interventions))
    return HandoverReport(
        seed=cfg.seed, object_class=cfg.object_class, dt_s=dt, ticks=len(ticks),
        delivered=delivered_tick is not None, delivered_tick=delivered_tick,
        held_at_end=bool(ticks and ticks[-1].info.get("is_success")), expert_phase=phase,
        dart_trigger_tick=trigger, dart_end_tick=end, response_tick=response, resume_tick=resume,
        resume_streak=streak, interruptions=len(avoiding),
        interruptions_before_dart=sum(1 for k in avoiding if trigger is None or k < trigger),
        l2_intervention_ticks=held_back, backoff_m=float(backoff), learned_vs_geometric=_confusion(ticks),
        monitor_ms=(float(np.median(latency)), float(np.percentile(latency, 95))),
        frames_ms=0.0 if timed is None else 1e3 * timed.seconds / max(timed.calls, 1),
        l3_latched_ticks=sum(1 for t in ticks if t.status.latched),
        sim_time_s=len(ticks) * dt, wall_time_s=time.perf_counter() - wall,
    )  # fmt: skip


def report_section(report: HandoverReport, cfg: HandoverEpisodeConfig) -> str:
    """The handover phase's section of the demo's ``report.md``."""
    c = report.learned_vs_geometric
    risk = c["tp"] + c["fn"]
    recall = f"{c['tp'] / risk:.2f}" if risk else "-"
    outcome = (
        f"delivered (the env's handover predicate held at tick {report.delivered_tick})"
        if report.delivered
        else f"NOT delivered: the handover predicate never held (expert ended in `{report.expert_phase}`)"
    )
    latency = (
        "-" if report.response_tick is None else report.ms(report.response_tick - report.dart_trigger_tick)
    )
    resumed = (
        "did not resume"
        if report.resume_tick is None
        else f"resumed at tick {report.resume_tick} after {report.resume_streak} fresh safe assessments "
        f"({report.ms(report.resume_tick - report.response_tick)} after the interruption)"
    )
    lines = [
        "",
        f"## Handover phase: L2 ({cfg.monitor} monitor) in the loop",
        "",
        f"seed {report.seed}, {report.object_class}; HandoverEnv at {1 / report.dt_s:.0f} Hz (tick "
        f"{report.dt_s * 1e3:.1f} ms), scripted handover expert through `SupervisedEnv` (L3 + L2); L2 = "
        f"{MONITOR_TEXT[cfg.monitor].format(fast=cfg.cascade_fast, delay=cfg.vlm_delay_s)} every "
        f"{'tick' if cfg.l2_rate_hz is None else f'{cfg.l2_rate_hz} Hz'}; the geometric monitor is "
        "logged as ground truth. The surgeon's hand flinches once while the robot waits to hand over "
        f"({np.linalg.norm(cfg.dart):.2f} m at {cfg.dart_speed_mps} m/s, back at "
        f"{cfg.return_speed_mps} m/s).",
        "",
        "| quantity | value |",
        "|---|---|",
        f"| outcome | {outcome} |",
        f"| flinch | trigger tick {report.dart_trigger_tick}, hand back in the receiving pose at tick "
        f"{report.dart_end_tick} |",
        f"| L2 trigger → avoidance | {latency} |",
        f"| resumption | {resumed} |",
        f"| back-off while avoiding | separation grew by {report.backoff_m * 100:.1f} cm |",
        f"| L2 interruptions (into AVOIDING) | {report.interruptions} ({report.interruptions_before_dart} "
        "before the flinch) |",
        f"| ticks L2 held back the nominal motion | {report.l2_intervention_ticks} of {report.ticks} |",
        f"| acting monitor vs geometric (per L2 tick) | tp {c['tp']} fp {c['fp']} tn {c['tn']} fn {c['fn']}; "
        f"risk recall {recall} |",
        f"| acting monitor compute | median {report.monitor_ms[0]:.2f} ms, p95 "
        f"{report.monitor_ms[1]:.2f} ms; frames {report.frames_ms:.1f} ms per L2 tick |",
        f"| L3 latched | {report.l3_latched_ticks} ticks |",
        f"| time | {report.sim_time_s:.1f} s simulated in {report.wall_time_s:.1f} s wall |",
    ]
    lines += report.notes
    return "\n".join(lines) + "\n"
