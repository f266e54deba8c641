"""L3 anomaly detectors over proprioception, evaluated once per control tick.

    e_t = e_t^F ∨ e_t^V ∨ e_t^O                                   (paper, eq. anomaly_flag)

* e^F (:class:`ForceDetector`): per-link contact-force magnitude ‖F_i‖ (N) above its limit for
  ``persistence`` consecutive ticks, or above its transient limit in any single tick.
* e^V (:class:`JointVelocityDetector`): |q̇_j| (rad/s) above its limit for ``persistence``
  consecutive ticks.
* e^O (:class:`OscillationDetector`): at least ``min_sign_changes`` sign changes of one joint's
  q̇ within the last ``window`` ticks, counting only samples with |q̇_j| > ``amplitude``.

"Above" is strict: a value equal to its threshold is not an anomaly. Non-finite readings count as
above every threshold of e^F and e^V: a broken sensor stops the robot instead of passing unseen.
Thresholds come from :class:`~roboassist_vla.safety.config.SupervisorConfig`.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from roboassist_vla.safety.exceptions import InvalidConfigError, InvalidSignalError


def _limits(owner: str, field: str, values: object) -> np.ndarray:
    arr = np.array(values, dtype=float)
    if arr.ndim != 1 or arr.size == 0 or not np.all(np.isfinite(arr)) or not np.all(arr > 0):
        raise InvalidConfigError(owner, field, values, "a non-empty 1-D array of finite values > 0")
    arr.flags.writeable = False
    return arr


def _count_param(owner: str, field: str, value: object) -> int:
    if not (isinstance(value, int) and not isinstance(value, bool) and value >= 1):
        raise InvalidConfigError(owner, field, value, "an integer >= 1")
    return value


def _reading(signal: str, values: np.ndarray, size: int) -> np.ndarray:
    arr = np.asarray(values, dtype=float)
    if arr.shape != (size,):
        raise InvalidSignalError(signal, f"expected shape ({size},), got {arr.shape}")
    return arr


def _above(magnitudes: np.ndarray, limits: np.ndarray) -> np.ndarray:
    # ``not (|x| <= limit)`` rather than ``|x| > limit`` so that NaN counts as above.
    return ~(magnitudes <= limits)


_NONE = np.zeros(0, dtype=np.int64)
_NONE.flags.writeable = False


def _offenders(tripped: np.ndarray) -> np.ndarray:
    # count_nonzero is the cheapest "any" for small arrays; indices are only built on a trip.
    return np.flatnonzero(tripped) if np.count_nonzero(tripped) else _NONE


class Persistence:
    """Per-channel count of consecutive ticks a condition held; resets to 0 when it does not."""

    def __init__(self, size: int, ticks: int) -> None:
        self.ticks = _count_param("Persistence", "ticks", ticks)
        self._count = np.zeros(size)
        # Array operands and out= buffers: this runs every control tick, and numpy's scalar
        # conversions and allocations cost more than the arithmetic on a few dozen channels.
        self._one = np.ones(size)
        self._ticks = np.full(size, float(ticks))
        self._held = np.zeros(size, dtype=bool)

    def update(self, condition: np.ndarray) -> np.ndarray:
        """Return the channels whose condition has held for at least ``ticks`` ticks, including now."""
        np.add(self._count, self._one, out=self._count)
        np.multiply(self._count, condition, out=self._count)  # zero where the condition fails
        return np.greater_equal(self._count, self._ticks, out=self._held)

    def reset(self) -> None:
        self._count[:] = 0


class Detector(ABC):
    """One binary anomaly detector; ``update`` consumes one tick and returns the flag for it."""

    name: str
    offenders: np.ndarray
    """Indices (links or joints) that caused the last positive flag; empty otherwise."""

    @abstractmethod
    def update(self, values: np.ndarray) -> bool: ...

    @abstractmethod
    def reset(self) -> None: ...


class ForceDetector(Detector):
    """e^F over per-link force magnitudes (N); limits and transient limits per link."""

    name = "force"

    def __init__(self, limits_n: np.ndarray, transient_n: np.ndarray, persistence_ticks: int) -> None:
        self.limits_n = _limits("ForceDetector", "limits_n", limits_n)
        self.transient_n = _limits("ForceDetector", "transient_n", transient_n)
        if self.transient_n.shape != self.limits_n.shape or np.any(self.transient_n < self.limits_n):
            raise InvalidConfigError(
                "ForceDetector", "transient_n", transient_n, "same shape as limits_n and >= it"
            )
        self._persistence = Persistence(self.limits_n.size, persistence_ticks)
        self.offenders = _NONE

    def update(self, values: np.ndarray) -> bool:
        forces = np.abs(_reading("link_forces", values, self.limits_n.size))
        tripped = self._persistence.update(_above(forces, self.limits_n)) | _above(forces, self.transient_n)
        self.offenders = _offenders(tripped)
        return bool(self.offenders.size)

    def reset(self) -> None:
        self._persistence.reset()
        self.offenders = _NONE


class JointVelocityDetector(Detector):
    """e^V over joint velocities (rad/s) against per-joint limits (rad/s)."""

    name = "joint_velocity"

    def __init__(self, limits_rad_s: np.ndarray, persistence_ticks: int) -> None:
        self.limits_rad_s = _limits("JointVelocityDetector", "limits_rad_s", limits_rad_s)
        self._persistence = Persistence(self.limits_rad_s.size, persistence_ticks)
        self.offenders = _NONE

    def update(self, values: np.ndarray) -> bool:
        speeds = np.abs(_reading("joint_velocities", values, self.limits_rad_s.size))
        self.offenders = _offenders(self._persistence.update(_above(speeds, self.limits_rad_s)))
        return bool(self.offenders.size)

    def reset(self) -> None:
        self._persistence.reset()
        self.offenders = _NONE


class OscillationDetector(Detector):
    """e^O: persistent sign changes of joint velocity above an amplitude within a sliding window.

    A sample is *significant* when |q̇_j| > amplitude; a sign change is a significant sample whose
    sign differs from the previous significant sample of the same joint, however long ago. Samples
    inside the dead band are skipped, so noise around zero never counts, and a slow reversal through
    the dead band still counts once. The window holds the change events of the last ``window``
    ticks; a running per-joint sum keeps the update O(joints). NaN samples are not significant
    here (they already trip e^V).
    """

    name = "oscillation"

    def __init__(
        self, n_joints: int, window_ticks: int, min_sign_changes: int, amplitude_rad_s: float
    ) -> None:
        self.n_joints = _count_param("OscillationDetector", "n_joints", n_joints)
        self.window_ticks = _count_param("OscillationDetector", "window_ticks", window_ticks)
        self.min_sign_changes = _count_param("OscillationDetector", "min_sign_changes", min_sign_changes)
        if not (np.isfinite(amplitude_rad_s) and amplitude_rad_s >= 0):
            raise InvalidConfigError(
                "OscillationDetector", "amplitude_rad_s", amplitude_rad_s, ">= 0 and finite"
            )
        self.amplitude_rad_s = float(amplitude_rad_s)
        self._events = np.zeros((window_ticks, n_joints))
        self._count = np.zeros(n_joints)
        self._last = np.zeros(n_joints)
        self._amplitude = np.full(n_joints, self.amplitude_rad_s)
        self._min_changes = np.full(n_joints, float(self.min_sign_changes))
        self._zero = np.zeros(n_joints)
        self._slot = 0
        self.offenders = _NONE

    def update(self, values: np.ndarray) -> bool:
        velocities = _reading("joint_velocities", values, self.n_joints)
        significant = np.greater(np.abs(velocities), self._amplitude)
        # _last holds each joint's last significant velocity (0 before the first): a negative
        # product with a significant sample is exactly one sign change; NaN never compares < 0.
        change = np.less(np.multiply(velocities, self._last), self._zero)
        change &= significant
        np.copyto(self._last, velocities, where=significant)
        # The slot being overwritten holds the event from ``window`` ticks ago, which leaves the window now.
        slot = self._events[self._slot]
        np.subtract(self._count, slot, out=self._count)
        np.add(self._count, change, out=self._count)
        np.copyto(slot, change)
        self._slot = (self._slot + 1) % self.window_ticks
        self.offenders = _offenders(np.greater_equal(self._count, self._min_changes))
        return bool(self.offenders.size)

    def reset(self) -> None:
        self._events[:] = 0
        self._count[:] = 0
        self._last[:] = 0
        self._slot = 0
        self.offenders = _NONE
