"""Every control tick of a manipulation env passes L3 and the :class:`~roboassist_vla.safety.SafetyArbiter`.

:class:`SupervisedEnv` wraps a :class:`~roboassist_vla.envs.base.RoboAssistEnv` (fixed-base skill
tasks: grasp, place, handover) so that the only way a :class:`~roboassist_vla.safety.MotionCommand`
reaches ``data.ctrl`` is, each tick:

1. read :class:`~roboassist_vla.safety.Proprioception` from the state the last tick left
   (:mod:`.proprioception`) and step the :class:`~roboassist_vla.safety.RuntimeSupervisor`
   (r_t^ext = the ``recovery`` argument);
2. while a handover runs (:meth:`SupervisedEnv.begin_handover`), on each L2 tick (every control tick,
   or every ``round(control rate / l2_rate_hz)``-th one) hand the L2 monitor the privileged
   interaction state (:mod:`.interaction_state`) and, with a ``frames`` hook, the camera frames
   rendered from the same ``MjData`` and stamped with the same time (the geometric monitor ignores
   them, the learned and VLM monitors judge them); then step the
   :class:`~roboassist_vla.safety.HandoverRegulator` every tick (its avoidance direction from the
   closest pair of the privileged state, which a body tracker would supply on hardware);
3. arbitrate L3 > L2 > L1 (``clearance_m`` of the pelvis to Ω_op for L1; the base is fixed here, so
   L1 only ever sees a zero base command);
4. turn the arbitrated command into the env action — ``hold`` (L3 latched): every body joint's PD
   target := the hold posture the supervisor captured at the latching tick (the damped hold: PD with
   damping about a fixed posture, zero base velocity), hand servos kept where they are; ``ee_velocity``:
   resolved rate (:mod:`.ee_velocity`); ``arm_targets``/``hand_targets`` as given; no arm command:
   hold the arm posture measured when it stopped being commanded; no hand command: servos keep theirs;
5. ``env.step`` (physics; a :class:`~.sim_faults.FaultHookMixin` env injects its faults here).

Latching terminates the current skill (``terminate_skill`` on that tick;
:attr:`SupervisedEnv.skill_terminated` stays set until :meth:`SupervisedEnv.start_skill`) and every
later motion command is rejected and replaced by the hold until a tick with ``recovery=True`` on
which no anomaly is present.

Synchronous monitors (:class:`~roboassist_vla.safety.InteractionMonitor`) answer within the tick.
An :class:`AsynchronousMonitor` (the VLM backend) never blocks the loop on a request in flight: each
tick its finished answer, if any, is polled and handed to the regulator, and on an L2 tick with no
request in flight the new frames are submitted (frames arriving while it is busy are dropped, not
queued). Its answers carry the time of the frames they judged, so the regulator refuses stale ones; a
timeout is a risk. (A VLM monitor in simulated time, ``VLMMonitorConfig.simulated_latency_s``, waits
in ``poll`` at the tick its answer is due if the HTTP reply is not in yet: the modelled latency, not a
blocked request.)
A ``reference`` monitor (the geometric ground truth) judges the same state on each L2 tick, for
the record only (:attr:`SupervisedTick.reference`).

``l2`` / ``l3`` = False switch a layer off for ablations: L3 off still runs the detectors (their
flags are reported) but hands the arbiter an unlatched status; L2 off hands it a NOMINAL decision.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import mujoco
import numpy as np

from roboassist_vla.envs.base import RoboAssistEnv
from roboassist_vla.runtime.ee_velocity import EEVelocityResolver
from roboassist_vla.runtime.interaction_state import InteractionStateReader
from roboassist_vla.runtime.proprioception import G1_MONITORED_LINKS, ProprioceptionReader
from roboassist_vla.safety.arbiter import ArbiterResult, InterventionLog, SafetyArbiter
from roboassist_vla.safety.command import MotionCommand
from roboassist_vla.safety.config import SafetyConfig
from roboassist_vla.safety.handover_regulator import HandoverDecision, HandoverMode, HandoverRegulator
from roboassist_vla.safety.interaction_monitor import Assessment, Frames, InteractionMonitor, InteractionState
from roboassist_vla.safety.monitors.geometric import GeometricMonitor, Proximity, closest_approach
from roboassist_vla.safety.navigation_regulator import NavigationRegulator
from roboassist_vla.safety.runtime_supervisor import RuntimeSupervisor, SupervisorStatus
from roboassist_vla.sim.exceptions import ConfigError
from roboassist_vla.sim.robot import G1_BODY_JOINTS

FrameHook = Callable[[mujoco.MjData, float], Frames]
"""``(data, time_s) -> Frames``: the cameras rendered from ``data``, stamped ``time_s`` (the env clock),
e.g. :meth:`~roboassist_vla.perception.interaction_classifier.frames.CameraFrameSource.capture`."""


@runtime_checkable
class AsynchronousMonitor(Protocol):
    """An L2 backend that answers later (:class:`~roboassist_vla.safety.monitors.VLMMonitor`).

    ``submit(frames)`` starts judging without blocking (False, nothing started, while busy);
    ``poll()`` returns each finished answer (or the timeout risk) once, else None.
    """

    name: str

    def submit(self, frames: Frames) -> bool: ...

    def poll(self) -> Assessment | None: ...


@dataclass(frozen=True, eq=False)
class SupervisedTick:
    """What one supervised tick saw and did (``status`` is the supervisor's own, even with L3 off)."""

    time_s: float
    status: SupervisorStatus
    assessment: Assessment | None
    proximity: Proximity | None
    decision: HandoverDecision | None
    result: ArbiterResult
    observation: Any
    info: dict[str, Any]
    frames: Frames | None = None  # what the frames hook rendered on this L2 tick
    reference: Assessment | None = None  # the reference monitor's answer on this L2 tick's state
    submitted: bool = False  # an asynchronous monitor took this tick's frames


@dataclass
class _L2Tick:
    """One tick of L2: the monitor's answer (if any), the closest pair, the regulator's decision, and
    what was handed in besides the state (frames, the reference's answer, whether they were submitted)."""

    assessment: Assessment | None = None
    proximity: Proximity | None = None
    decision: HandoverDecision | None = None
    frames: Frames | None = None
    reference: Assessment | None = None
    submitted: bool = False


class SupervisedEnv:
    """See the module docstring.

    ``interaction`` overrides how the L2 state is read (e.g. camera-limited); ``frames`` renders the
    cameras for visual monitors; ``l2_rate_hz`` (None: the control rate) sets how often L2 judges;
    ``reference`` judges the same observations for the record.
    """

    def __init__(
        self,
        env: RoboAssistEnv,
        cfg: SafetyConfig | None = None,
        l2: bool = True,
        l3: bool = True,
        monitor: InteractionMonitor | AsynchronousMonitor | None = None,
        interaction: Callable[[mujoco.MjData, float], InteractionState] | None = None,
        frames: FrameHook | None = None,
        l2_rate_hz: float | None = None,
        reference: InteractionMonitor | None = None,
    ) -> None:
        self.env = env
        self.cfg = cfg or SafetyConfig()
        self.l2, self.l3 = l2, l3
        model = env.model
        self.proprioception = ProprioceptionReader(model, G1_BODY_JOINTS, G1_MONITORED_LINKS)
        self.supervisor = RuntimeSupervisor(
            self.cfg.supervisor, self.proprioception.velocity_limits, self.proprioception.link_regions
        )
        self.log = InterventionLog()
        self.arbiter = SafetyArbiter(NavigationRegulator.from_config(self.cfg.navigation), self.log)
        self.regulator = HandoverRegulator(self.cfg.handover)
        self.monitor = monitor or GeometricMonitor(self.cfg.geometric)
        self.reference = reference
        self._frames = frames
        if isinstance(self.monitor, AsynchronousMonitor) and frames is None:
            raise ConfigError("frames", None, f"a frame hook: the {self.monitor.name} monitor judges frames")
        self.l2_period_ticks = self._l2_period(env.control_dt, l2_rate_hz)
        side = env.layout.primary_side
        self.interaction_reader = InteractionStateReader(
            model, env.scene.surgeon, robot_sides=("left", "right")
        )
        self._interaction = interaction or self.interaction_reader.read
        self.resolver = EEVelocityResolver(model, env.layout.arm_joints(), f"{side}_hand_grasp_site")
        self._arm_qpos = np.array([model.jnt_qposadr[model.joint(j).id] for j in env.layout.arm_joints()])
        self._hand_act = np.array([model.actuator(a).id for a in env.layout.hand_actuators()])
        self._n_arm = len(self._arm_qpos)
        self._l2_tick = 0  # L2 ticks are counted from begin_handover
        self.handover_active = False
        self.skill_terminated = False
        self._arm_hold: np.ndarray | None = None
        self.ticks = 0

    @staticmethod
    def _l2_period(control_dt: float, l2_rate_hz: float | None) -> int:
        if l2_rate_hz is None:
            return 1
        control_hz = 1.0 / control_dt
        if not 0.0 < l2_rate_hz <= control_hz * (1.0 + 1e-9):
            raise ConfigError("l2_rate_hz", l2_rate_hz, f"in (0, {control_hz:.1f}] Hz (the control rate)")
        return max(1, round(control_hz / l2_rate_hz))

    # ---------------------------------------------------------------------------- skill lifecycle
    def reset(self, seed: int | None = None) -> tuple[Any, dict[str, Any]]:
        """Reset the env and every layer (a fresh supervisor: a new episode starts unlatched)."""
        obs, info = self.env.reset(seed=seed)
        self.supervisor = RuntimeSupervisor(
            self.cfg.supervisor, self.proprioception.velocity_limits, self.proprioception.link_regions
        )
        self.regulator.reset()
        self.interaction_reader.reset()
        self.resolver.reset()
        self.handover_active = self.skill_terminated = False
        self._arm_hold = None
        self.ticks = 0
        return obs, info

    def begin_handover(self) -> None:
        """L2 starts judging; the regulator starts PAUSED and needs K fresh safe assessments."""
        self.regulator.reset()
        self.handover_active = True
        self._l2_tick = 0

    def end_handover(self) -> None:
        self.handover_active = False

    def start_skill(self) -> None:
        """A new skill begins (after a latch-terminated one and a recovery)."""
        self.skill_terminated = False

    # ---------------------------------------------------------------------------------- the tick
    def _status(self, recovery: bool) -> SupervisorStatus:
        # Stamped with the env's episode clock (env.time), shared with the surgeon script and the faults.
        status = self.supervisor.step(self.proprioception.read(self.env.data, self.env.time), recovery)
        if self.l3:
            return status
        return status.bypassed()

    def _l2(self, now: float) -> _L2Tick:
        if not self.handover_active:
            return _L2Tick()
        state = self._interaction(self.env.data, now)
        out = _L2Tick(proximity=closest_approach(state))
        due = self._l2_tick % self.l2_period_ticks == 0
        self._l2_tick += 1
        if due:
            out.frames = None if self._frames is None else self._frames(self.env.data, now)
            out.reference = None if self.reference is None else self.reference.assess(out.frames, state)
        if isinstance(self.monitor, AsynchronousMonitor):
            # Poll first: a finished request frees the slot for this tick's frames.
            out.assessment = self.monitor.poll()
            if out.frames is not None:
                out.submitted = self.monitor.submit(out.frames)
        elif due:
            out.assessment = self.monitor.assess(out.frames, state)
        if self.l2:
            out.decision = self.regulator.step(now, out.assessment, out.proximity)
        else:
            out.decision = HandoverDecision(now, HandoverMode.NOMINAL, None, 0, "L2 off")
        return out

    def _action(self, command: MotionCommand) -> np.ndarray:
        env, data = self.env, self.env.data
        hand = data.ctrl[self._hand_act].copy()
        if command.hold:
            hold = self.supervisor.hold_posture
            assert hold is not None, "latched without a hold posture"
            env.pd.targets[:] = hold
            self.resolver.reset()
            return np.concatenate([hold[[env.pd.joint_index[j] for j in env.layout.arm_joints()]], hand])
        if command.arm_targets is not None:
            arm, self._arm_hold = np.asarray(command.arm_targets), None
            self.resolver.reset()
        elif command.ee_velocity is not None:
            arm, self._arm_hold = self.resolver.targets(data, command.ee_velocity, env.control_dt), None
        else:
            if self._arm_hold is None:
                self._arm_hold = data.qpos[self._arm_qpos].copy()
            arm = self._arm_hold
            self.resolver.reset()
        if command.hand_targets is not None:
            hand = np.asarray(command.hand_targets)
        return np.concatenate([arm, hand])

    def step(self, command: MotionCommand, recovery: bool = False) -> SupervisedTick:
        """One control tick: sensors → L3 → L2 → arbiter → action → physics."""
        now = float(self.env.time)
        status = self._status(recovery)
        l2 = self._l2(now)
        clearance = float(self.env.omega.clearance(self.env.data.body("pelvis").xpos[:2]))
        result = self.arbiter.arbitrate(now, command, status, l2.decision, clearance)
        if result.terminate_skill:
            self.skill_terminated = True
        action = self._action(result.command)
        obs, _, _, _, info = self.env.step(action)
        self.ticks += 1
        return SupervisedTick(
            now, status, l2.assessment, l2.proximity, l2.decision, result, obs, info,
            l2.frames, l2.reference, l2.submitted,
        )  # fmt: skip
