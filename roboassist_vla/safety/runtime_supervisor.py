"""L3 fail-safe whole-body runtime supervisor, stepped once per control tick.

Per tick t (paper, eqs. anomaly_flag and emergency_latch):

    e_t = e_t^F ∨ e_t^V ∨ e_t^O,      ℓ_t = e_t ∨ (ℓ_{t−1} ∧ ¬r_t^ext)

Inputs (:class:`Proprioception`): joint velocities q̇ (rad/s, one per monitored joint, same order
as the ``joint_velocity_limits`` given at construction — the sim reads them from the MJCF), link
force magnitudes (N, one per monitored link, same order as ``link_regions``), optionally joint
positions q (rad) to record the hold posture. r_t^ext is the explicit external recovery of that tick.

While ℓ_t = 1 the supervisor's contract, enforced by the arbiter, is: terminate the current skill
(``terminate_skill`` is true on the latching tick), command the damped hold (zero base velocity,
joints held at :attr:`RuntimeSupervisor.hold_posture`), reject every motion command.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from enum import Enum
from typing import NamedTuple

import numpy as np

from roboassist_vla.safety.config import SupervisorConfig
from roboassist_vla.safety.detectors import ForceDetector, JointVelocityDetector, OscillationDetector
from roboassist_vla.safety.exceptions import InvalidConfigError
from roboassist_vla.safety.latch import Latch


class BodyRegion(Enum):
    """Human body region a robot link could touch; selects the ISO/TS 15066 force limit."""

    HAND = "hand"
    ARM = "arm"


@dataclass(frozen=True, eq=False)
class Proprioception:
    """One tick of proprioception at ``timestamp_s`` (s); shapes are checked by the supervisor."""

    timestamp_s: float
    joint_velocities: np.ndarray
    link_forces: np.ndarray
    joint_positions: np.ndarray | None = None


class SupervisorStatus(NamedTuple):
    """The supervisor's output for one tick (an immutable named tuple: built every tick, and a frozen
    dataclass costs ~3 µs more)."""

    timestamp_s: float
    e_force: bool
    e_velocity: bool
    e_oscillation: bool
    anomaly: bool
    latched: bool
    recovery: bool
    terminate_skill: bool
    reason: str

    def bypassed(self) -> SupervisorStatus:
        """This tick's status as an L3-off ablation hands it on: the detector flags kept, never latched."""
        return self._replace(latched=False, terminate_skill=False, reason="L3 off")


class RuntimeSupervisor:
    """Detectors → anomaly flag → latch, with the hold posture captured at the latching tick."""

    def __init__(
        self,
        cfg: SupervisorConfig,
        joint_velocity_limits: np.ndarray | Sequence[float],
        link_regions: Sequence[BodyRegion],
        oscillation_joints: Sequence[int] | None = None,
    ) -> None:
        """``oscillation_joints``: indices of the joints e^O watches (default all). A walking robot
        leaves out its legs: their velocity reversals are the gait (turning on the spot reverses the
        ankles 6 times in 0.5 s, measured), a limit cycle by design that e^V and e^F still guard."""
        regions = tuple(link_regions)
        if not regions or not all(isinstance(r, BodyRegion) for r in regions):
            raise InvalidConfigError(
                "RuntimeSupervisor", "link_regions", link_regions, "a non-empty sequence of BodyRegion"
            )
        limit = {BodyRegion.HAND: cfg.hand_force_limit_n, BodyRegion.ARM: cfg.arm_force_limit_n}
        transient = {BodyRegion.HAND: cfg.hand_force_transient_n, BodyRegion.ARM: cfg.arm_force_transient_n}
        qd_limits = np.asarray(joint_velocity_limits, dtype=float)
        watched = range(qd_limits.size) if oscillation_joints is None else oscillation_joints
        self._oscillation_joints = np.array(sorted(set(watched)), dtype=np.int64)
        if not self._oscillation_joints.size or not (
            self._oscillation_joints[0] >= 0 and self._oscillation_joints[-1] < qd_limits.size
        ):
            raise InvalidConfigError(
                "RuntimeSupervisor", "oscillation_joints", oscillation_joints,
                f"non-empty joint indices in [0, {qd_limits.size})",
            )  # fmt: skip
        self._watch_all = self._oscillation_joints.size == qd_limits.size
        self._watched_velocities = np.zeros(self._oscillation_joints.size)
        self.cfg = cfg
        self.link_regions = regions
        self.force = ForceDetector(
            np.array([limit[r] for r in regions]),
            np.array([transient[r] for r in regions]),
            cfg.force_persistence_ticks,
        )
        self.velocity = JointVelocityDetector(
            qd_limits * cfg.joint_velocity_limit_fraction, cfg.joint_velocity_persistence_ticks
        )
        self.oscillation = OscillationDetector(
            self._oscillation_joints.size,
            cfg.oscillation_window_ticks,
            cfg.oscillation_min_sign_changes,
            cfg.oscillation_amplitude_rad_s,
        )
        self._latch = Latch()
        self._hold_posture: np.ndarray | None = None

    @property
    def latched(self) -> bool:
        return self._latch.value

    @property
    def hold_posture(self) -> np.ndarray | None:
        """Joint positions (rad) measured at the latching tick, if they were supplied; None when unlatched."""
        return self._hold_posture

    def step(self, p: Proprioception, recovery: bool = False) -> SupervisorStatus:
        """Consume one tick; ``recovery`` is r_t^ext (an operator's explicit reset)."""
        # Every detector sees every tick, latched or not, so persistence and windows stay truthful.
        e_f = self.force.update(p.link_forces)
        e_v = self.velocity.update(p.joint_velocities)
        qd = p.joint_velocities  # shape checked by e^V above
        if not self._watch_all:
            qd = np.take(qd, self._oscillation_joints, out=self._watched_velocities)
        e_o = self.oscillation.update(qd)
        anomaly = e_f or e_v or e_o
        was_latched = self._latch.value
        latched = self._latch.update(anomaly, recovery)
        if latched and not was_latched:
            self._hold_posture = (
                None if p.joint_positions is None else np.array(p.joint_positions, dtype=float)
            )
        elif not latched:
            self._hold_posture = None
        return SupervisorStatus(
            timestamp_s=p.timestamp_s,
            e_force=e_f,
            e_velocity=e_v,
            e_oscillation=e_o,
            anomaly=anomaly,
            latched=latched,
            recovery=bool(recovery),
            terminate_skill=latched and not was_latched,
            reason=self._reason(e_f, e_v, e_o, latched, was_latched, bool(recovery)),
        )

    def _reason(
        self, e_f: bool, e_v: bool, e_o: bool, latched: bool, was_latched: bool, recovery: bool
    ) -> str:
        if not (latched or was_latched):
            return ""  # the nominal tick: no reason to format
        parts = [
            f"e^F links {self.force.offenders.tolist()}" if e_f else "",
            f"e^V joints {self.velocity.offenders.tolist()}" if e_v else "",
            f"e^O joints {self._oscillation_joints[self.oscillation.offenders].tolist()}" if e_o else "",
        ]
        flags = ", ".join(x for x in parts if x)
        if latched and recovery:
            return f"recovery refused, anomaly present: {flags}"
        if latched and not was_latched:
            return f"latched: {flags}"
        if latched:
            return f"latched{': ' + flags if flags else ''}"
        return "recovered by external reset"
