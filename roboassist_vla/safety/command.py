"""The motion command every skill sends towards the whole-body controller, through the arbiter.

Frames and units:

* ``base``: planar base velocity in the robot base (pelvis-yaw) frame: vx, vy in m/s, yaw_rate in
  rad/s — the command of the walking controller.
* ``arm_targets`` / ``hand_targets``: joint position targets (rad) in the order the controller
  defines; ``None`` means "no motion: hold the current measured posture", never "keep the last
  target" (which would keep moving towards it).
* ``ee_velocity``: world-frame linear velocity (m/s) of the active end effector, resolved by the
  arm IK; used by the L2 avoidance motion. Exclusive with ``arm_targets``.
* ``handover_nominal``: the command is nominal handover motion, which L2 may override.
* ``hold``: L3 damped hold of the whole body (zero base velocity, joints held with damping at the
  posture measured when the latch set).

Commands are immutable; their arrays are copied and made read-only, and non-finite values are
rejected at construction, so no NaN can reach the controller through this type.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from roboassist_vla.safety.exceptions import InvalidCommandError


@dataclass(frozen=True)
class BaseVelocity:
    """(vx, vy) m/s and yaw_rate rad/s in the robot base frame."""

    vx: float = 0.0
    vy: float = 0.0
    yaw_rate: float = 0.0

    def __post_init__(self) -> None:
        if math.isfinite(self.vx) and math.isfinite(self.vy) and math.isfinite(self.yaw_rate):
            return  # the every-tick path: one test, the field is only looked up to name it
        for name in ("vx", "vy", "yaw_rate"):
            if not math.isfinite(getattr(self, name)):
                raise InvalidCommandError(f"base.{name}", f"{getattr(self, name)!r} is not finite")

    @property
    def planar_speed(self) -> float:
        """‖(vx, vy)‖ (m/s)."""
        return math.hypot(self.vx, self.vy)

    def scaled(self, alpha: float) -> BaseVelocity:
        """α · v for the whole vector (vx, vy, yaw_rate), as in v_cmd = α(d)·v_nom."""
        return BaseVelocity(alpha * self.vx, alpha * self.vy, alpha * self.yaw_rate)

    def is_zero(self) -> bool:
        return self.vx == 0.0 and self.vy == 0.0 and self.yaw_rate == 0.0


ZERO_BASE = BaseVelocity()


def _frozen_vector(name: str, value: object, length: int | None = None) -> np.ndarray | None:
    if value is None:
        return None
    arr = np.array(value, dtype=float)
    if arr.ndim != 1 or (length is not None and arr.shape[0] != length):
        expected = f"({length},)" if length is not None else "1-D"
        raise InvalidCommandError(name, f"expected shape {expected}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InvalidCommandError(name, "contains a non-finite value")
    arr.flags.writeable = False
    return arr


def _same(a: np.ndarray | None, b: np.ndarray | None) -> bool:
    if a is None or b is None:
        return a is b
    return a.shape == b.shape and bool(np.array_equal(a, b))


@dataclass(frozen=True, eq=False)
class MotionCommand:
    """One tick's motion request; see the module docstring for frames and units."""

    base: BaseVelocity = field(default_factory=BaseVelocity)
    arm_targets: np.ndarray | None = None
    hand_targets: np.ndarray | None = None
    ee_velocity: np.ndarray | None = None
    handover_nominal: bool = False
    hold: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.base, BaseVelocity):
            raise InvalidCommandError("base", f"expected BaseVelocity, got {type(self.base).__name__}")
        object.__setattr__(self, "arm_targets", _frozen_vector("arm_targets", self.arm_targets))
        object.__setattr__(self, "hand_targets", _frozen_vector("hand_targets", self.hand_targets))
        object.__setattr__(self, "ee_velocity", _frozen_vector("ee_velocity", self.ee_velocity, length=3))
        if self.arm_targets is not None and self.ee_velocity is not None:
            raise InvalidCommandError(
                "ee_velocity", "set together with arm_targets; the arm takes one of the two"
            )
        if self.hold and not self.is_stationary():
            raise InvalidCommandError("hold", "a hold command carries no motion (zero base, no targets)")

    def with_base(self, base: BaseVelocity) -> MotionCommand:
        """This command with ``base`` as its base velocity (how L1 regulates a command).

        The arrays were validated and made read-only when this command was built, so they are
        shared instead of copied and checked again: this runs on every L1 intervention tick.
        """
        if not isinstance(base, BaseVelocity):
            raise InvalidCommandError("base", f"expected BaseVelocity, got {type(base).__name__}")
        if self.hold and not base.is_zero():
            raise InvalidCommandError("hold", "a hold command carries no motion (zero base, no targets)")
        command = object.__new__(MotionCommand)
        for name, value in self.__dict__.items():
            object.__setattr__(command, name, value)
        object.__setattr__(command, "base", base)
        return command

    def is_stationary(self) -> bool:
        """True when the command asks for no motion at all."""
        moving_ee = self.ee_velocity is not None and bool(np.any(self.ee_velocity != 0.0))
        return (
            self.base.is_zero() and self.arm_targets is None and self.hand_targets is None and not moving_ee
        )

    def same_as(self, other: MotionCommand) -> bool:
        """Field-wise equality (arrays compared exactly)."""
        return (
            self.base == other.base
            and _same(self.arm_targets, other.arm_targets)
            and _same(self.hand_targets, other.hand_targets)
            and _same(self.ee_velocity, other.ee_velocity)
            and self.handover_nominal == other.handover_nominal
            and self.hold == other.hold
        )


HOLD = MotionCommand(hold=True)
"""The L3 damped-hold command: the only command that leaves the arbiter while latched."""
