"""Geometric L2 backend on privileged capsule state: the ground truth the other backends are scored against.

For a surgeon part h and a robot part r (3-D capsules, world frame), with c_h, c_r the closest
points of their axes:

    d     = ‖c_r − c_h‖ − r_h − r_r                  (m, negative when overlapping)
    n     = (c_r − c_h) / ‖c_r − c_h‖                (unit, from surgeon towards robot)
    v_h   = max(0,  n · v_h)                         (m/s, the surgeon part's speed towards the robot)
    v_r   = max(0, −n · v_r)                         (m/s, the robot part's speed towards the surgeon)
    v_cl  = max(0, −n · (v_r − v_h))                 (m/s, the rate at which d shrinks)
    S_p   = v_h·(T_r + T_s) + v_r·T_r + v_r²/(2 a_s) + C + Z_d + Z_r   (ISO/TS 15066 Eq. (1))

Which parts are protected by S_p and which are the handover target (constants and their sources in
:class:`~roboassist_vla.safety.separation_config.SpeedSeparationConfig`):

* *protected pairs* (ISO/TS 15066 speed-and-separation monitoring): a surgeon body part (torso,
  head, legs, arms) or the non-receiving hand against any robot part, and the receiving limb while
  it does not present (tilted more than ``presenting_max_tilt_rad`` from level, with no measurable
  axis, or moving faster than ``presenting_max_speed_mps``). Risk when d < S_p: "unexpected
  proximity" when d is below the static margin C + Z_d + Z_r, else "approach";
* *target pairs* (ISO/TS 15066 power and force limiting): the presenting receiving limb
  (:attr:`PartKind.SURGEON_RECEIVING`, hand and forearm) against any robot part. Contact is the
  handover (the object, the robot's fingers and wrist meet the receiving hand), so no distance rule;
  risk ("fast approach") when the parts close faster than ``receiving_contact_speed_mps`` and
  d < S_p, i.e. contact above the transient-contact speed of the hand region is due before the
  robot could stop;
* every pair: a surgeon hand or receiving limb moving faster than ``sudden_hand_speed_mps`` within
  ``near_distance_m`` of a robot part is a "sudden hand motion".

The first rule that fires (pairs in part order, rules in the order above: sudden hand motion first)
names the risk; the label is safe only when no pair fires. Confidence is 1 (exact on its inputs);
latency is the compute time.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from enum import StrEnum

import numpy as np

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
from roboassist_vla.safety.monitors.separation import max_tilt_rad, protective_separation
from roboassist_vla.safety.separation_config import SpeedSeparationConfig

_EPS = 1e-9
_HANDS = (PartKind.SURGEON_HAND, PartKind.SURGEON_RECEIVING)


class RiskCause(StrEnum):
    """Why the geometric monitor said risk: the paper's "unexpected proximity or human motion"."""

    SUDDEN_HAND_MOTION = "sudden hand motion"
    PROXIMITY = "unexpected proximity"
    APPROACH = "approach"
    FAST_APPROACH = "fast approach"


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


@dataclass(frozen=True, eq=False)
class PairKinematics:
    """Distance (m), unit direction surgeon → robot (None when the axes meet) and the directed
    speeds of one surgeon–robot pair (m/s, see the module docstring)."""

    surgeon: BodyPart
    robot: BodyPart
    distance_m: float
    direction: np.ndarray | None
    human_speed_mps: float
    robot_speed_mps: float
    closing_mps: float


def pair_kinematics(h: BodyPart, r: BodyPart) -> PairKinematics:
    d, c_r, c_h = capsule_distance(r.capsule, h.capsule)
    gap = c_r - c_h
    norm = float(np.linalg.norm(gap))
    if norm < _EPS:
        return PairKinematics(h, r, d, None, 0.0, 0.0, 0.0)
    n = gap / norm
    v_h, v_r = float(n @ h.velocity), float(n @ r.velocity)
    return PairKinematics(h, r, d, n, max(0.0, v_h), max(0.0, -v_r), max(0.0, v_h - v_r))


def _pairs(state: InteractionState) -> list[PairKinematics]:
    return [pair_kinematics(h, r) for h in state.surgeon for r in state.robot]


def _extent(parts: tuple[BodyPart, ...]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Midpoints (n×3), half length + radius (n), speed ‖v‖ (n) of each part's capsule."""
    mids = np.array([(p.capsule.a + p.capsule.b) / 2 for p in parts])
    reach = np.array([np.linalg.norm(p.capsule.b - p.capsule.a) / 2 + p.capsule.radius for p in parts])
    speed = np.array([np.linalg.norm(p.velocity) for p in parts])
    return mids, reach, speed


def distance_lower_bounds(state: InteractionState) -> np.ndarray:
    """A lower bound (m) of every pair's d, surgeon × robot: every point of a capsule lies within half
    its length plus its radius of its axis' midpoint, so d ≥ ‖m_h − m_r‖ − ρ_h − ρ_r."""
    mid_h, rho_h, _ = _extent(state.surgeon)
    mid_r, rho_r, _ = _extent(state.robot)
    return np.linalg.norm(mid_h[:, None, :] - mid_r[None, :, :], axis=2) - rho_h[:, None] - rho_r[None, :]


def closest_approach(state: InteractionState) -> Proximity:
    """The surgeon–robot pair with the smallest separation (ties: first in part order).

    Pairs are measured in order of their distance lower bound and the search stops once the bound
    exceeds the best distance found, so most far pairs are never measured exactly."""
    bounds = distance_lower_bounds(state)
    n_r = len(state.robot)
    best: tuple[float, int, PairKinematics] | None = None
    for flat in np.argsort(bounds, axis=None, kind="stable"):
        if best is not None and bounds.flat[flat] > best[0]:
            break
        i, j = divmod(int(flat), n_r)
        p = pair_kinematics(state.surgeon[i], state.robot[j])
        if best is None or (p.distance_m, int(flat)) < (best[0], best[1]):
            best = (p.distance_m, int(flat), p)
    assert best is not None  # InteractionState has at least one part per side
    p = best[2]
    return Proximity(p.distance_m, p.direction, p.surgeon.name, p.robot.name)


def receiving_presents(state: InteractionState, cfg: SpeedSeparationConfig) -> bool:
    """True when the receiving limb's parts are held level and steady enough to receive."""
    limb = [p for p in state.surgeon if p.kind is PartKind.SURGEON_RECEIVING]
    tilt = max_tilt_rad(p.capsule for p in limb)
    steady = all(float(np.linalg.norm(p.velocity)) <= cfg.presenting_max_speed_mps for p in limb)
    return tilt is not None and tilt <= cfg.presenting_max_tilt_rad and steady


class GeometricMonitor(InteractionMonitor):
    """Speed-and-separation risk from capsule distances and velocities; see the module docstring."""

    name = "geometric"

    def __init__(self, cfg: SpeedSeparationConfig | None = None) -> None:
        self.cfg = cfg or SpeedSeparationConfig()
        if not isinstance(self.cfg, SpeedSeparationConfig):
            raise InvalidSignalError(
                "GeometricMonitor.cfg", f"expected SpeedSeparationConfig, got {type(self.cfg).__name__}"
            )

    def separation_m(self, p: PairKinematics) -> float:
        """S_p (m) of the pair from its directed speeds."""
        return protective_separation(
            p.human_speed_mps, p.robot_speed_mps, float(np.linalg.norm(p.robot.velocity)), self.cfg
        )

    def _pair_reason(self, p: PairKinematics, presents: bool) -> str:
        cfg = self.cfg
        tag = f"{p.surgeon.name}–{p.robot.name}"
        hand_speed = float(np.linalg.norm(p.surgeon.velocity))
        if (
            p.surgeon.kind in _HANDS
            and hand_speed > cfg.sudden_hand_speed_mps
            and p.distance_m <= cfg.near_distance_m
        ):
            return f"{RiskCause.SUDDEN_HAND_MOTION} {tag}: {hand_speed:.2f} m/s at d = {p.distance_m:.3f} m"
        s_p = self.separation_m(p)
        if not p.distance_m < s_p:
            return ""
        target = p.surgeon.kind is PartKind.SURGEON_RECEIVING
        if target and presents:
            if p.closing_mps > cfg.receiving_contact_speed_mps:
                return (
                    f"{RiskCause.FAST_APPROACH} {tag}: closing at {p.closing_mps:.2f} m/s > "
                    f"{cfg.receiving_contact_speed_mps} m/s, d = {p.distance_m:.3f} m < S_p = {s_p:.3f} m"
                )
            return ""
        cause = RiskCause.PROXIMITY if p.distance_m < cfg.static_margin_m else RiskCause.APPROACH
        posture = " (receiving limb not presenting)" if target else ""
        return f"{cause} {tag}{posture}: d = {p.distance_m:.3f} m < S_p = {s_p:.3f} m"

    def _may_fire(self, state: InteractionState) -> np.ndarray:
        """Pairs (surgeon × robot, bool) whose rules could fire: the distance lower bound is within
        the largest S_p the parts' total speeds allow (S_p with directed speeds is never larger), or
        within ``near_distance_m`` for a hand fast enough to be a sudden motion. The other pairs cannot
        fire, so skipping them leaves the answer unchanged (property-tested against all pairs)."""
        cfg = self.cfg
        _, _, v_h = _extent(state.surgeon)
        _, _, v_r = _extent(state.robot)
        vh, vr = v_h[:, None], v_r[None, :]
        s_max = vh * (cfg.reaction_time_s + vr / cfg.arm_decel_mps2) + vr * cfg.reaction_time_s
        s_max = s_max + vr * vr / (2.0 * cfg.arm_decel_mps2) + cfg.static_margin_m
        hand = np.array([p.kind in _HANDS for p in state.surgeon])
        fast = (hand & (v_h > cfg.sudden_hand_speed_mps))[:, None]
        reach = np.maximum(s_max, np.where(fast, cfg.near_distance_m, -np.inf))
        return distance_lower_bounds(state) <= reach

    def risk_reason(self, state: InteractionState, prune: bool = True) -> str:
        """The first rule that fires (module docstring), or "" when every pair is clear; ``prune``
        False measures every pair exactly (the reference the pruned search is tested against)."""
        presents = receiving_presents(state, self.cfg)
        candidates = self._may_fire(state) if prune else None
        for i, h in enumerate(state.surgeon):
            for j, r in enumerate(state.robot):
                if candidates is not None and not candidates[i, j]:
                    continue
                reason = self._pair_reason(pair_kinematics(h, r), presents)
                if reason:
                    return reason
        return ""

    def assess(self, frames: Frames | None, state: InteractionState | None) -> Assessment:
        if state is None:
            raise InvalidSignalError("state", "the geometric backend judges privileged state; got None")
        start = time.perf_counter()
        reason = self.risk_reason(state)
        latency = time.perf_counter() - start
        label = Label.RISK if reason else Label.SAFE
        return Assessment(label, 1.0, latency, state.timestamp_s, self.name, reason or "all pairs clear")
