"""Geometric L2 backend on privileged capsule state: the ground truth the other backends are scored against.

For a surgeon part h and a robot part r (3-D capsules, world frame), with c_h, c_r the closest
points of their axes:

    d     = ‖c_r − c_h‖ − r_h − r_r                          (m, negative when overlapping)
    n     = (c_r − c_h) / ‖c_r − c_h‖                        (unit, from surgeon towards robot)
    v_app = max(0, −n · (v_r − v_h))                         (m/s, rate at which d shrinks)

Rules (thresholds in :class:`~roboassist_vla.safety.config.GeometricMonitorConfig`), risk if any:

1. proximity: d < d_min for the pair, with d_min = body_min_separation_m for a surgeon body part and
   hand_arm_min_separation_m for surgeon hand vs robot arm; surgeon hand vs robot hand has no
   distance rule (contact is the handover);
2. approach: v_app > 0 and d − d_min ≤ v_app · time_to_contact_s for the same pairs;
3. sudden hand motion: a surgeon hand with ‖v_h‖ > hand_speed_risk_mps within near_distance_m of
   any robot part.

The answer has confidence 1 (it is exact on its inputs); latency is the compute time.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from roboassist_vla.safety.config import GeometricMonitorConfig
from roboassist_vla.safety.exceptions import InvalidSignalError
from roboassist_vla.safety.geometry import capsule_distance
from roboassist_vla.safety.interaction_monitor import (
    Assessment,
    BodyPart,
    Frames,
    InteractionMonitor,
    InteractionState,
    Label,
    PartKind,
)

_EPS = 1e-9


@dataclass(frozen=True, eq=False)
class Proximity:
    """The closest surgeon–robot pair: separation (m) and the unit direction that increases it.

    ``away_direction`` (world frame) points from the surgeon's closest point to the robot's; it is
    ``None`` when the two axes intersect and no direction is defined.
    """

    separation_m: float
    away_direction: np.ndarray | None
    surgeon_part: str
    robot_part: str


@dataclass(frozen=True)
class _Pair:
    surgeon: BodyPart
    robot: BodyPart
    distance_m: float
    approach_mps: float
    direction: np.ndarray | None


def _pair(h: BodyPart, r: BodyPart) -> _Pair:
    d, c_r, c_h = capsule_distance(r.capsule, h.capsule)
    gap = c_r - c_h
    norm = float(np.linalg.norm(gap))
    if norm < _EPS:
        return _Pair(h, r, d, 0.0, None)
    n = gap / norm
    return _Pair(h, r, d, max(0.0, -float(n @ (r.velocity - h.velocity))), n)


def _pairs(state: InteractionState) -> list[_Pair]:
    return [_pair(h, r) for h in state.surgeon for r in state.robot]


def closest_approach(state: InteractionState) -> Proximity:
    """The surgeon–robot pair with the smallest separation (ties: first in part order)."""
    best = min(_pairs(state), key=lambda p: p.distance_m)
    return Proximity(best.distance_m, best.direction, best.surgeon.name, best.robot.name)


class GeometricMonitor(InteractionMonitor):
    """Rule-based risk from capsule distances and velocities; see the module docstring."""

    name = "geometric"

    def __init__(self, cfg: GeometricMonitorConfig | None = None) -> None:
        self.cfg = cfg or GeometricMonitorConfig()

    def _min_separation(self, pair: _Pair) -> float | None:
        if pair.surgeon.kind is PartKind.SURGEON_BODY:
            return self.cfg.body_min_separation_m
        if pair.robot.kind is PartKind.ROBOT_ARM:
            return self.cfg.hand_arm_min_separation_m
        return None

    def _risk_reason(self, pairs: list[_Pair]) -> str:
        for p in pairs:
            d_min = self._min_separation(p)
            tag = f"{p.surgeon.name}–{p.robot.name}"
            if d_min is not None and p.distance_m < d_min:
                return f"proximity {tag}: d = {p.distance_m:.3f} m < {d_min} m"
            if (
                d_min is not None
                and p.approach_mps > 0
                and p.distance_m - d_min <= p.approach_mps * self.cfg.time_to_contact_s
            ):
                return f"approach {tag}: d = {p.distance_m:.3f} m closing at {p.approach_mps:.2f} m/s"
            hand_speed = float(np.linalg.norm(p.surgeon.velocity))
            if (
                p.surgeon.kind is PartKind.SURGEON_HAND
                and hand_speed > self.cfg.hand_speed_risk_mps
                and p.distance_m <= self.cfg.near_distance_m
            ):
                return f"sudden hand motion {tag}: {hand_speed:.2f} m/s at d = {p.distance_m:.3f} m"
        return ""

    def assess(self, frames: Frames | None, state: InteractionState | None) -> Assessment:
        if state is None:
            raise InvalidSignalError("state", "the geometric backend judges privileged state; got None")
        start = time.perf_counter()
        reason = self._risk_reason(_pairs(state))
        latency = time.perf_counter() - start
        label = Label.RISK if reason else Label.SAFE
        return Assessment(label, 1.0, latency, state.timestamp_s, self.name, reason or "all pairs clear")
