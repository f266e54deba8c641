"""Clearance-dependent velocity scaling α(d) ∈ [0, 1] of L1 (paper, eq. navigation_safety).

Every family satisfies, for clearance d in metres (d > 0 outside Ω_op):

* α(d) = 0 for d ≤ 0 and for NaN (an unknown clearance is treated as boundary contact);
* α is monotone non-decreasing in d and α(d) ∈ [0, 1];
* α(d) = 1 for d ≥ :meth:`VelocityScaling.full_speed_distance`.

The base class enforces the first and the last rule once, so a family only defines α on
0 < d < d_full: the last holds exactly, where a family's formula evaluated at d_full may round to
one float step below 1 (the SSM inverse's square root does).
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod

from roboassist_vla.safety.config import NavigationConfig


class VelocityScaling(ABC):
    """α(d): the fraction of the nominal locomotion command allowed at clearance d (m)."""

    _full_speed_m: float
    """:meth:`full_speed_distance`, cached by the family's constructor (α runs every tick)."""

    def __call__(self, d: float) -> float:
        # Written as ``not d > 0`` so that NaN also gives 0.
        if not d > 0.0:
            return 0.0
        if d >= self._full_speed_m:
            return 1.0
        return self._alpha_outside(d)

    @abstractmethod
    def _alpha_outside(self, d: float) -> float:
        """α for 0 < d < full_speed_distance(); must be monotone non-decreasing with values in [0, 1]."""

    @abstractmethod
    def full_speed_distance(self) -> float:
        """Smallest clearance (m) from which α = 1."""


class LinearRampScaling(VelocityScaling):
    """α(d) = clip((d − d_stop) / (d_slow − d_stop), 0, 1), with 0 ≤ d_stop < d_slow (m).

    Zero inside the stop band d ≤ d_stop, full speed beyond d_slow. Because α depends on d only (as in
    the paper), a robot inside the stop band stays stopped even when commanded away from Ω_op, until
    the clearance grows (the surgeon moves) or an operator intervenes.
    """

    def __init__(self, d_stop_m: float, d_slow_m: float) -> None:
        # Validation lives in NavigationConfig; building from it keeps one source of truth.
        cfg = NavigationConfig(scaling="linear", d_stop_m=d_stop_m, d_slow_m=d_slow_m)
        self.d_stop_m = cfg.d_stop_m
        self.d_slow_m = cfg.d_slow_m
        self._full_speed_m = self.full_speed_distance()

    def _alpha_outside(self, d: float) -> float:
        return min(max((d - self.d_stop_m) / (self.d_slow_m - self.d_stop_m), 0.0), 1.0)

    def full_speed_distance(self) -> float:
        return self.d_slow_m


class SpeedSeparationScaling(VelocityScaling):
    """Speed-and-separation monitoring in the spirit of ISO/TS 15066:2016 §5.5.4.

    The protective separation distance for a robot speed v is (ISO/TS 15066, eq. 1)

        S_p(v) = S_h + S_r + S_s + C + Z,   S_h = v_h·(T_r + T_s),  S_r = v·T_r,
        S_s = v² / (2·a),  T_s = v / a,

    with v_h the human approach speed (m/s; 1.6 m/s walking speed of ISO 13855:2010), T_r the
    robot reaction time (s), a the robot's braking deceleration (m/s², constant-deceleration stop),
    C the intrusion distance (m) and Z = Z_d + Z_r the position uncertainties (m). The largest speed
    whose stop still ends before the protective distance, S_p(v) ≤ d, is the positive root of a
    quadratic in v:

        D = d − v_h·T_r − C − Z,   B = T_r + v_h / a,
        v_allow(d) = −a·B + sqrt(a²·B² + 2·a·D)  for D > 0, else 0,

    and α(d) = min(1, v_allow(d) / v_max) with v_max the largest nominal planar speed. So α·v_nom is
    an allowed speed for every ‖v_nom‖ ≤ v_max. v_allow grows with D, hence α is monotone; α = 1 from
    d_full = S_p(v_max). The human is conservatively assumed to approach (α uses d only).
    """

    def __init__(
        self,
        human_speed_mps: float,
        reaction_time_s: float,
        robot_decel_mps2: float,
        intrusion_m: float,
        position_uncertainty_m: float,
        max_speed_mps: float,
    ) -> None:
        cfg = NavigationConfig(
            scaling="ssm",
            human_speed_mps=human_speed_mps,
            reaction_time_s=reaction_time_s,
            robot_decel_mps2=robot_decel_mps2,
            intrusion_m=intrusion_m,
            position_uncertainty_m=position_uncertainty_m,
            max_speed_mps=max_speed_mps,
        )
        self.v_h = cfg.human_speed_mps
        self.t_r = cfg.reaction_time_s
        self.a = cfg.robot_decel_mps2
        self.offset_m = (
            cfg.human_speed_mps * cfg.reaction_time_s + cfg.intrusion_m + cfg.position_uncertainty_m
        )
        self.v_max = cfg.max_speed_mps
        self._b = self.t_r + self.v_h / self.a
        self._full_speed_m = self.full_speed_distance()

    def protective_distance(self, v: float) -> float:
        """S_p(v) (m) for robot speed v (m/s)."""
        return v * v / (2.0 * self.a) + v * self._b + self.offset_m

    def allowed_speed(self, d: float) -> float:
        """v_allow(d) (m/s): the largest speed with S_p(v) ≤ d; 0 when even standing still is too close."""
        slack = d - self.offset_m
        if not slack > 0.0:
            return 0.0
        ab = self.a * self._b
        return -ab + math.sqrt(ab * ab + 2.0 * self.a * slack)

    def _alpha_outside(self, d: float) -> float:
        return min(self.allowed_speed(d) / self.v_max, 1.0)

    def full_speed_distance(self) -> float:
        return self.protective_distance(self.v_max)


def make_velocity_scaling(cfg: NavigationConfig) -> VelocityScaling:
    """Build the α family named by ``cfg.scaling``."""
    if cfg.scaling == "linear":
        return LinearRampScaling(cfg.d_stop_m, cfg.d_slow_m)
    return SpeedSeparationScaling(
        cfg.human_speed_mps,
        cfg.reaction_time_s,
        cfg.robot_decel_mps2,
        cfg.intrusion_m,
        cfg.position_uncertainty_m,
        cfg.max_speed_mps,
    )
