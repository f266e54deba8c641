"""The surgeon's receiving palm as the handover expert perceives it: one pose reading per control tick.

:class:`PalmTracker` turns successive readings of the palm (world position, palm normal, time) into
what a handover needs to know: how fast the palm moves, whether it is tilted from palm-up, and
whether it is *offered*: held out inside the handover zone, level and still for a while. A reading
that comes after a gap (the expert was not stepped, e.g. while L2 held the handover back) starts
the stillness count again: the palm was not watched in between, so it cannot be vouched for.

Positions in metres (world frame), speeds in m/s, times in seconds of the simulation clock.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class PalmOffer:
    """When a palm counts as offered (and when as withdrawn, with hysteresis)."""

    still_speed_mps: float = 0.05  # below this the palm counts as still
    still_for_s: float = 0.2  # how long it must have been still (and watched) to be offered
    max_tilt_rad: float = 0.35  # palm normal from world up (≈ 20°): held palm-up to receive
    # An offered palm is withdrawn once it moves faster than this, or tilts past
    # ``withdraw_tilt_rad``: a wobble between the two speeds neither offers nor withdraws.
    withdraw_speed_mps: float = 0.12
    withdraw_tilt_rad: float = 0.5
    max_gap_s: float = 0.1  # readings further apart than this do not continue a still run


class PalmTracker:
    """Speed, tilt and the offered state of one palm from per-tick readings (module docstring)."""

    def __init__(self, offer: PalmOffer | None = None) -> None:
        self.offer = offer or PalmOffer()
        self.reset()

    def reset(self) -> None:
        self.position: np.ndarray | None = None  # last reading, world, m
        self.speed_mps = math.inf  # unknown until two readings
        self.tilt_rad = math.inf
        self.in_zone = False
        self._time_s = -math.inf
        self._still_since_s: float | None = None
        self.last_offered: np.ndarray | None = None  # where the palm was when last offered, world, m

    def update(self, time_s: float, position: np.ndarray, normal: np.ndarray, in_zone: bool) -> None:
        """One reading: palm surface centre and unit palm normal (world), inside the handover zone."""
        position = np.asarray(position, dtype=float).copy()
        dt = time_s - self._time_s
        if dt <= 0.0 and self.position is not None:
            return  # the same instant read twice: nothing new
        if self.position is not None and dt <= self.offer.max_gap_s:
            self.speed_mps = float(np.linalg.norm(position - self.position)) / dt
        else:
            self.speed_mps = math.inf  # first reading, or after a gap: the motion in between is unknown
        self.tilt_rad = math.acos(float(np.clip(np.asarray(normal, dtype=float)[2], -1.0, 1.0)))
        self.in_zone = bool(in_zone)
        if self.speed_mps >= self.offer.still_speed_mps:
            self._still_since_s = None
        elif self._still_since_s is None:
            self._still_since_s = self._time_s  # still since the previous reading
        self.position, self._time_s = position, time_s
        if self.offered:
            self.last_offered = position

    @property
    def offered(self) -> bool:
        """Inside the zone, level, and still for at least ``still_for_s`` of watched time."""
        o = self.offer
        still = self._still_since_s is not None and self._time_s - self._still_since_s >= o.still_for_s
        return self.in_zone and self.tilt_rad <= o.max_tilt_rad and still

    @property
    def withdrawn(self) -> bool:
        """Seen moving fast, tilted away or out of the zone: stop going in (looser than not
        :attr:`offered`; an unknown speed, after a gap, is not a withdrawal but not an offer either)."""
        o = self.offer
        fast = math.isfinite(self.speed_mps) and self.speed_mps > o.withdraw_speed_mps
        return not self.in_zone or self.tilt_rad > o.withdraw_tilt_rad or fast
