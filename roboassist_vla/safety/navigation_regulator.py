"""L1 surgeon-aware navigation regulation (paper, eq. navigation_safety).

    v_cmd = 0                 if d ≤ 0 (boundary contact or entry; also d unknown / NaN)
    v_cmd = α(d) · v_nom      if d > 0

applied to the whole base command (vx, vy, yaw_rate) in the robot base frame, whenever locomotion
is enabled: navigation and transport (walking while holding an object) alike, because the
regulator looks only at the base velocity and never at what the hands do.
"""

from __future__ import annotations

import math
import numbers
from typing import NamedTuple

from roboassist_vla.safety.command import ZERO_BASE, BaseVelocity
from roboassist_vla.safety.config import NavigationConfig
from roboassist_vla.safety.exceptions import InvalidCommandError, InvalidConfigError, InvalidSignalError
from roboassist_vla.safety.velocity_scaling import (
    SpeedSeparationScaling,
    VelocityScaling,
    make_velocity_scaling,
)

# Relative tolerance on the speed limit, so a command computed as exactly v_max passes.
_SPEED_TOLERANCE = 1e-9


class NavigationDecision(NamedTuple):
    """What L1 did this tick: the regulated command, α, the clearance it used, and why.

    An immutable named tuple rather than a frozen dataclass: it is built every tick (~3 µs cheaper).
    """

    command: BaseVelocity
    alpha: float
    clearance_m: float
    reason: str


def clearance_value(clearance_m: object) -> float:
    """``clearance_m`` as a float (m): a real number, finite or NaN (unknown); else the safety error.

    ±inf is refused: no protected region yields it (the region is non-empty), so it is a wiring bug,
    and +inf would grant full speed. A bool or a non-number is refused rather than coerced.
    """
    if type(clearance_m) is not float:
        if isinstance(clearance_m, bool) or not isinstance(clearance_m, numbers.Real):
            raise InvalidSignalError(
                "clearance_m", f"expected a float (m), got {type(clearance_m).__name__} {clearance_m!r}"
            )
        clearance_m = float(clearance_m)
    if math.isinf(clearance_m):
        raise InvalidSignalError("clearance_m", f"expected a finite float (m) or NaN, got {clearance_m}")
    return clearance_m


class NavigationRegulator:
    """Scales nominal base velocity commands by α(d) of the configured family."""

    def __init__(self, scaling: VelocityScaling, max_speed_mps: float) -> None:
        # The same rules as NavigationConfig, so a hand-built regulator is no weaker than from_config's.
        if not isinstance(scaling, VelocityScaling):
            raise InvalidConfigError("NavigationRegulator", "scaling", scaling, "a VelocityScaling")
        ok = (
            isinstance(max_speed_mps, (int, float))
            and not isinstance(max_speed_mps, bool)
            and math.isfinite(max_speed_mps)
            and max_speed_mps > 0
        )
        if not ok:
            raise InvalidConfigError("NavigationRegulator", "max_speed_mps", max_speed_mps, "> 0 and finite")
        if isinstance(scaling, SpeedSeparationScaling) and not max_speed_mps <= scaling.v_max:
            # SSM's α = 1 certifies speeds up to its own v_max only.
            raise InvalidConfigError(
                "NavigationRegulator", "max_speed_mps", max_speed_mps, f"<= the SSM v_max ({scaling.v_max})"
            )
        self.scaling = scaling
        self.max_speed_mps = float(max_speed_mps)

    @classmethod
    def from_config(cls, cfg: NavigationConfig) -> NavigationRegulator:
        return cls(make_velocity_scaling(cfg), cfg.max_speed_mps)

    def regulate(self, v_nom: BaseVelocity, clearance_m: float) -> NavigationDecision:
        """Return v_cmd for nominal command ``v_nom`` at signed clearance ``clearance_m`` (m).

        Raises :class:`InvalidCommandError` when ‖(vx, vy)‖ exceeds ``max_speed_mps``: α = 1 certifies
        only speeds up to that limit, so a faster nominal command is a bug upstream, not a case to
        clip quietly. Raises :class:`InvalidSignalError` for a clearance that is not a finite float
        or NaN (:func:`clearance_value`).
        """
        clearance_m = clearance_value(clearance_m)
        if v_nom.planar_speed > self.max_speed_mps * (1.0 + _SPEED_TOLERANCE):
            raise InvalidCommandError(
                "base",
                f"planar speed {v_nom.planar_speed:.3f} m/s exceeds max_speed_mps {self.max_speed_mps}",
            )
        if math.isnan(clearance_m):
            return NavigationDecision(ZERO_BASE, 0.0, clearance_m, "clearance unknown (NaN): stop")
        if clearance_m <= 0.0:
            return NavigationDecision(
                ZERO_BASE, 0.0, clearance_m, f"d = {clearance_m:.3f} m <= 0: stop at Ω_op"
            )
        alpha = self.scaling(clearance_m)
        if alpha == 1.0:  # far from Ω_op, the common tick: the nominal command itself
            return NavigationDecision(v_nom, alpha, clearance_m, "")
        return NavigationDecision(
            v_nom.scaled(alpha), alpha, clearance_m, f"d = {clearance_m:.3f} m: α = {alpha:.3f}"
        )
