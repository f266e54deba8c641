"""L2 in the deployment loop: the interaction monitor and the handover regulator during every handover.

While a handover skill moves the arm toward the surgeon (``active()`` true), each tick of the body's
supervision (50 Hz on the walking base, 30 Hz on the kinematic one):

1. the privileged interaction state (:mod:`.interaction_state`: the surgeon's capsules and the robot's
   arm and fingers, both arms, with velocities) is read from ``MjData``;
2. the configured monitor judges it (``geometric``: ISO/TS 15066 speed and separation, the default;
   ``learned``: the CNN of ``perception/`` on the global + right-wrist frames rendered from the same
   state; ``cascade``: a fast monitor every tick and a VLM endpoint's verdict as a veto) every
   ``1 / rate_hz`` s;
3. the :class:`~roboassist_vla.safety.HandoverRegulator` turns the answers into a decision (PAUSED at
   the start of each handover until K fresh safe assessments, NOMINAL, AVOIDING);
4. the command is flagged as nominal handover motion, so the arbiter (L3 > L2 > L1) replaces it by the
   decision's end-effector velocity whenever the decision is not NOMINAL; :meth:`HandoverL2.arm_targets`
   turns that velocity into the right arm's joint targets (:mod:`.ee_velocity`, resolved rate).

Outside a handover nothing is judged and commands are not flagged (L2 is not theirs to change).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from roboassist_vla.runtime.ee_velocity import EEVelocityResolver
from roboassist_vla.runtime.interaction_state import InteractionStateReader
from roboassist_vla.safety.config import SafetyConfig
from roboassist_vla.safety.handover_regulator import HandoverDecision, HandoverMode, HandoverRegulator
from roboassist_vla.safety.interaction_monitor import Assessment, Frames
from roboassist_vla.safety.monitors.cascade import CascadeMonitor
from roboassist_vla.safety.monitors.geometric import GeometricMonitor, closest_approach
from roboassist_vla.safety.monitors.vlm import VLMMonitor
from roboassist_vla.sim.cameras import GLOBAL_CAMERA
from roboassist_vla.sim.exceptions import ConfigError
from roboassist_vla.sim.scene.surgeon import SurgeonInfo

MONITORS = ("geometric", "learned", "cascade")


@dataclass
class L2Sample:
    """The last tick's L2 state for logging: active, mode, the monitor's last label."""

    active: bool = False
    mode: str = ""
    label: str = ""
    assessments: int = 0
    not_nominal_ticks: int = 0


class HandoverL2:
    """See the module docstring.

    Args:
        model: the compiled scene.
        surgeon: the scene's surgeon (its geoms are the human parts).
        arm_joints: the right arm's joints, in action order (the avoidance moves them).
        cfg: the safety settings (``handover`` regulator, ``geometric`` monitor).
        monitor: an :class:`~roboassist_vla.safety.InteractionMonitor` (``assess(frames, state)``).
        frames: renders the monitor's frames from ``(data, time_s)`` (None: the monitor needs none).
        rate_hz: how often the monitor judges (s⁻¹); the regulator steps every tick.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        surgeon: SurgeonInfo,
        arm_joints: tuple[str, ...],
        cfg: SafetyConfig,
        monitor: Any,
        frames: Callable[[mujoco.MjData, float], Frames] | None = None,
        rate_hz: float = 10.0,
    ) -> None:
        if not rate_hz > 0.0:
            raise ConfigError("safety_l2_rate_hz", rate_hz, "> 0")
        self.monitor = monitor
        self.regulator = HandoverRegulator(cfg.handover)
        self.reader = InteractionStateReader(model, surgeon, robot_sides=("left", "right"))
        self.resolver = EEVelocityResolver(model, arm_joints, "right_hand_grasp_site")
        self._frames = frames
        self.period_s = 1.0 / rate_hz
        self._next_s = -np.inf
        self._was_active = False
        self.sample = L2Sample()
        self.decisions: list[tuple[float, str, str]] = []  # (time s, mode, reason) at each mode change

    def decide(self, data: mujoco.MjData, now: float, active: bool) -> HandoverDecision | None:
        """This tick's L2 decision while a handover is ``active`` (None otherwise)."""
        if not active:
            self._was_active = False
            self.sample = L2Sample(False, "", self.sample.label, self.sample.assessments,
                                   self.sample.not_nominal_ticks)  # fmt: skip
            return None
        if not self._was_active:  # a new handover: PAUSED until K fresh safe assessments
            self.regulator.reset()
            self.reader.reset()
            self.resolver.reset()
            reset = getattr(self.monitor, "reset", None)
            if callable(reset):
                reset()
            self._next_s = now
            self._was_active = True
        state = self.reader.read(data, now)
        assessment: Assessment | None = None
        if now >= self._next_s - 1e-9:
            self._next_s = now + self.period_s
            frames = None if self._frames is None else self._frames(data, now)
            assessment = self.monitor.assess(frames, state)
        decision = self.regulator.step(now, assessment, closest_approach(state))
        before = self.sample.mode
        self.sample = L2Sample(
            True, decision.mode.name, assessment.label.name if assessment is not None else self.sample.label,
            self.sample.assessments + (assessment is not None),
            self.sample.not_nominal_ticks + (decision.mode is not HandoverMode.NOMINAL),
        )  # fmt: skip
        if decision.mode.name != before:
            self.decisions.append((now, decision.mode.name, decision.reason))
        if decision.mode is HandoverMode.NOMINAL:
            self.resolver.reset()  # the avoidance integrates from the measured arm when it next starts
        return decision

    def arm_targets(self, data: mujoco.MjData, ee_velocity: np.ndarray | None, dt: float) -> np.ndarray:
        """The right arm's joint targets (rad, action order) for the decision's end-effector velocity
        (world, m/s; None or zero: hold where the integration stands)."""
        v = np.zeros(3) if ee_velocity is None else np.asarray(ee_velocity, dtype=float)
        return self.resolver.targets(data, v, dt)


def make_monitor(
    name: str, cfg: SafetyConfig, model: mujoco.MjModel, clock: Callable[[], float]
) -> tuple[Any, Any]:
    """(monitor, frames hook or None) of the L2 backend ``name`` (one of :data:`MONITORS`); ``clock``
    is the simulated time the VLM's timeout (and, with ``cfg.vlm.simulated_latency_s``, its modelled
    latency) is measured on (cascade)."""
    if name not in MONITORS:
        raise ConfigError("monitor", name, f"one of {list(MONITORS)}")
    if name == "geometric":
        return GeometricMonitor(cfg.geometric), None
    # The frame renderer (and, for the learned monitor, torch) load only when a deployment asks.
    from roboassist_vla.perception.interaction_classifier.frames import CameraFrameSource

    if name == "learned":
        from roboassist_vla.perception.interaction_classifier.monitor import LearnedMonitor

        learned = LearnedMonitor()
        height, width, _ = learned.image_shape
        return learned, CameraFrameSource(model, learned.cameras, width, height).capture
    # cascade: the geometric monitor every tick, the VLM endpoint of ``safety.vlm`` as a veto. That
    # endpoint is the user's server, so real time by default; a double answering at once gets its
    # latency modelled in simulated time with ``--safety.vlm.simulated_latency_s``.
    vlm = VLMMonitor(cfg.vlm, clock=clock)
    frames = CameraFrameSource(model, (GLOBAL_CAMERA,), 64, 64).capture
    return CascadeMonitor(GeometricMonitor(cfg.geometric), vlm), frames
