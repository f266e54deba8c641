"""L3 anomaly detectors over proprioception, evaluated once per control tick.

    e_t = e_t^F ∨ e_t^V ∨ e_t^O                                   (paper, eq. anomaly_flag)

* e^F (:class:`ForceDetector`): per-link contact-force magnitude ‖F_i‖ (N) above its limit now and
  on at least ``persistence`` of the last 2·``persistence`` − 1 ticks, or above its transient limit
  in any single tick.
* e^V (:class:`JointVelocityDetector`): |q̇_j| (rad/s) above its limit now and on at least
  ``persistence`` of the last 2·``persistence`` − 1 ticks.
* e^O (:class:`OscillationDetector`): at least ``min_sign_changes`` sign changes of one joint's
  q̇ within the last ``window`` ticks, counting only samples with |q̇_j| > ``amplitude``.

Persistence is a majority over a window rather than a run of consecutive ticks, so a fault that
comes and goes (a contact chattering in the solver, a sensor dropping out every other tick) trips
like a steady one, after at most 2·``persistence`` − 1 ticks instead of never; a steady fault still
trips on its ``persistence``-th tick. "Above" is strict: a value equal to its threshold is not an
anomaly. A non-finite reading (NaN, ±inf) is not a measurement that persistence could filter: it
trips e^F and e^V in the tick it arrives, so a broken sensor stops the robot however intermittent.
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
    """Per channel: the condition held now and on at least ``ticks`` of the last 2·``ticks`` − 1 ticks.

    With ``ticks`` = 1 this is "holds now". The window is a ring of per-tick conditions and a running
    count per channel, so a tick costs a few array operations whatever the window length.
    """

    def __init__(self, size: int, ticks: int) -> None:
        self.ticks = _count_param("Persistence", "ticks", ticks)
        self.window_ticks = 2 * ticks - 1
        self._ring = np.zeros((self.window_ticks, size))
        self._count = np.zeros(size)  # conditions held per channel inside the window
        self._slot = 0
        # Array operands and out= buffers: this runs every control tick, and numpy's scalar
        # conversions and allocations cost more than the arithmetic on a few dozen channels.
        self._ticks = np.full(size, float(ticks))
        self._held = np.zeros(size, dtype=bool)
        self._pending = 0  # clean ticks still to push before the window holds no condition

    def _push(self, condition: np.ndarray | None) -> None:
        row = self._ring[self._slot]
        np.subtract(self._count, row, out=self._count)  # the tick leaving the window
        if condition is None:
            row[:] = 0.0
        else:
            np.copyto(row, condition)
            np.add(self._count, row, out=self._count)
        self._slot = (self._slot + 1) % self.window_ticks

    def update(self, condition: np.ndarray) -> np.ndarray:
        """Channels whose condition holds now and on at least ``ticks`` ticks of the window."""
        self._push(condition)
        # After window − 1 clean ticks the only condition left is in the slot the next push clears.
        self._pending = self.window_ticks - 1
        np.greater_equal(self._count, self._ticks, out=self._held)
        return np.logical_and(self._held, condition, out=self._held)

    def clear(self) -> None:
        """A tick on which the condition held nowhere (O(1) once the window holds no condition)."""
        if self._pending:
            self._push(None)
            self._pending -= 1

    def reset(self) -> None:
        """Forget the window, as a new instance."""
        self._ring[:] = 0.0
        self._count[:] = 0.0
        self._slot = 0
        self._pending = 0


class Exceedance:
    """|x_i| above a per-channel limit, persistent over the window; NaN counts as above.

    The nominal tick (every channel within its limit) costs three array operations and, once the
    window holds no exceedance, no persistence work: what keeps the supervisor's every-tick path cheap.
    """

    def __init__(self, owner: str, field: str, limits: object, ticks: int) -> None:
        self.limits = _limits(owner, field, limits)
        self.persistence = Persistence(self.limits.size, ticks)
        self.magnitude = np.zeros(self.limits.size)
        """|x| of the last tick."""
        self._within = np.zeros(self.limits.size, dtype=bool)

    def update(self, values: np.ndarray) -> np.ndarray | None:
        """Channels tripped this tick (persistent or non-finite), or None when no channel is above now."""
        np.abs(values, out=self.magnitude)
        within = np.less_equal(self.magnitude, self.limits, out=self._within)  # NaN is never within
        if np.count_nonzero(within) == within.size:
            self.persistence.clear()
            return None
        held = self.persistence.update(~within)
        return held | ~np.isfinite(self.magnitude)

    def reset(self) -> None:
        self.persistence.reset()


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
        self._exceedance = Exceedance("ForceDetector", "limits_n", limits_n, persistence_ticks)
        self.limits_n = self._exceedance.limits
        self.transient_n = _limits("ForceDetector", "transient_n", transient_n)
        if self.transient_n.shape != self.limits_n.shape or np.any(self.transient_n < self.limits_n):
            raise InvalidConfigError(
                "ForceDetector", "transient_n", transient_n, "same shape as limits_n and >= it"
            )
        self.offenders = _NONE

    def update(self, values: np.ndarray) -> bool:
        held = self._exceedance.update(_reading("link_forces", values, self.limits_n.size))
        if held is None:  # nothing above its limit, so nothing above its (larger) transient limit
            self.offenders = _NONE
            return False
        self.offenders = _offenders(held | _above(self._exceedance.magnitude, self.transient_n))
        return bool(self.offenders.size)

    def reset(self) -> None:
        self._exceedance.reset()
        self.offenders = _NONE


class JointVelocityDetector(Detector):
    """e^V over joint velocities (rad/s) against per-joint limits (rad/s)."""

    name = "joint_velocity"

    def __init__(self, limits_rad_s: np.ndarray, persistence_ticks: int) -> None:
        self._exceedance = Exceedance(
            "JointVelocityDetector", "limits_rad_s", limits_rad_s, persistence_ticks
        )
        self.limits_rad_s = self._exceedance.limits
        self.offenders = _NONE

    def update(self, values: np.ndarray) -> bool:
        held = self._exceedance.update(_reading("joint_velocities", values, self.limits_rad_s.size))
        self.offenders = _NONE if held is None else _offenders(held)
        return bool(self.offenders.size)

    def reset(self) -> None:
        self._exceedance.reset()
        self.offenders = _NONE


class OscillationDetector(Detector):
    """e^O: persistent sign changes of joint velocity above an amplitude within a sliding window.

    A sample is *significant* when |q̇_j| > amplitude; a sign change is a significant sample whose
    sign differs from the previous significant sample of the same joint, however long ago. Samples
    inside the dead band are skipped, so noise around zero never counts, and a slow reversal through
    the dead band still counts once. The window holds the change events of the last ``window``
    ticks. NaN samples are not significant here (they already trip e^V).

    Plain Python over the joints: per joint it is a comparison and a sign, where numpy's per-call
    overhead would cost more than the arithmetic (2.5× slower, measured); the window keeps, per
    tick, the joints that changed, so a tick costs O(joints + changes).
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
        self.reset()

    def update(self, values: np.ndarray) -> bool:
        velocities = _reading("joint_velocities", values, self.n_joints).tolist()
        amplitude, last_sign, changed = self.amplitude_rad_s, self._last_sign, []
        for joint, qd in enumerate(velocities):
            if qd > amplitude:  # NaN is neither above nor below: not significant
                if last_sign[joint] < 0:
                    changed.append(joint)
                last_sign[joint] = 1
            elif qd < -amplitude:
                if last_sign[joint] > 0:
                    changed.append(joint)
                last_sign[joint] = -1
        # The slot being overwritten holds the changes from ``window`` ticks ago, which leave now.
        count, threshold = self._count, self.min_sign_changes
        for joint in self._window[self._slot]:
            count[joint] -= 1
            if count[joint] < threshold:
                self._oscillating.discard(joint)
        for joint in changed:
            count[joint] += 1
            if count[joint] >= threshold:
                self._oscillating.add(joint)
        self._window[self._slot] = changed
        self._slot = (self._slot + 1) % self.window_ticks
        self.offenders = np.array(sorted(self._oscillating), dtype=np.int64) if self._oscillating else _NONE
        return bool(self._oscillating)

    def reset(self) -> None:
        self._last_sign = [0] * self.n_joints  # sign of each joint's last significant sample, 0 before
        self._count = [0] * self.n_joints  # changes of each joint inside the window
        self._window: list[list[int]] = [[] for _ in range(self.window_ticks)]
        self._slot = 0
        self._oscillating: set[int] = set()  # joints whose count reaches min_sign_changes
        self.offenders = _NONE
