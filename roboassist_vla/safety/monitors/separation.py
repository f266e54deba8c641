"""Speed-and-separation terms of the geometric monitor: the protective separation and the posture test.

Pure functions of measured speeds and capsule axes; the constants and their sources are in
:class:`~roboassist_vla.safety.separation_config.SpeedSeparationConfig`.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

from roboassist_vla.safety.geometry import Capsule
from roboassist_vla.safety.separation_config import SpeedSeparationConfig

_MIN_AXIS_M = 0.01  # a capsule shorter than this (a fingertip sphere) has no direction to judge


def protective_separation(
    human_speed_mps: float, robot_speed_mps: float, robot_total_speed_mps: float, cfg: SpeedSeparationConfig
) -> float:
    """ISO/TS 15066 Eq. (1), S_p (m), for directed speeds v_h, v_r ≥ 0 (m/s) and the robot part's
    total speed ‖v_robot‖ (m/s), which sets its stopping time T_s = ‖v_robot‖ / a_s.

    S_p = v_h·(T_r + T_s) + v_r·T_r + v_r²/(2·a_s) + C + Z_d + Z_r: non-decreasing in every speed.
    """
    stopping_time = robot_total_speed_mps / cfg.arm_decel_mps2
    return (
        human_speed_mps * (cfg.reaction_time_s + stopping_time)
        + robot_speed_mps * cfg.reaction_time_s
        + robot_speed_mps * robot_speed_mps / (2.0 * cfg.arm_decel_mps2)
        + cfg.static_margin_m
    )


def tilt_from_level_rad(capsule: Capsule) -> float | None:
    """Angle (rad, in [0, π/2]) between the capsule's axis and the horizontal plane of the world
    frame (z up); None for a capsule too short to have a direction."""
    axis = capsule.b - capsule.a
    length = math.sqrt(float(axis @ axis))
    if length < _MIN_AXIS_M:
        return None
    return math.asin(min(1.0, abs(float(axis[2])) / length))


def max_tilt_rad(capsules: Iterable[Capsule]) -> float | None:
    """The largest tilt from level over the capsules that have an axis; None when none has one (a
    posture that cannot be measured is not a presenting one)."""
    tilts = [t for t in (tilt_from_level_rad(c) for c in capsules) if t is not None]
    return max(tilts, default=None)
