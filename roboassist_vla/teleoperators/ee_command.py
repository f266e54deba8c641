"""The command every end-effector teleoperator emits: palm velocity, hand closure, base velocity.

As a LeRobot action (a flat dict of floats, :data:`EE_COMMAND_KEYS`):

- ``ee.vx, ee.vy, ee.vz``: palm linear velocity, m/s, in the robot (pelvis) frame: x forward,
  y left, z up.
- ``ee.wx, ee.wy, ee.wz``: palm angular velocity, rad/s, robot-frame axes.
- ``hand.closure``: how closed the hand should be, 0 = open .. 1 = the grasp preset fully closed.
- ``base.vx, base.vy, base.wz``: base velocity, m/s forward / left in the base frame and rad/s about
  z (used only by robots with a moving base).

Velocities rather than per-call displacements: the robot integrates them over its own control period,
so the motion does not depend on how fast the teleop loop polls the device.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from roboassist_vla.teleoperators.exceptions import TeleopConfigError

EE_LINEAR_KEYS = ("ee.vx", "ee.vy", "ee.vz")
EE_ANGULAR_KEYS = ("ee.wx", "ee.wy", "ee.wz")
HAND_KEY = "hand.closure"
BASE_KEYS = ("base.vx", "base.vy", "base.wz")
EE_COMMAND_KEYS: tuple[str, ...] = (*EE_LINEAR_KEYS, *EE_ANGULAR_KEYS, HAND_KEY, *BASE_KEYS)


@dataclass(frozen=True)
class EECommand:
    """One end-effector command (units: see the module docstring)."""

    linear: tuple[float, float, float] = (0.0, 0.0, 0.0)
    angular: tuple[float, float, float] = (0.0, 0.0, 0.0)
    hand_closure: float = 0.0
    base: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        for name in ("linear", "angular", "base"):
            value = getattr(self, name)
            if len(value) != 3 or not np.all(np.isfinite(value)):
                raise TeleopConfigError(f"EECommand.{name}", value, "3 finite numbers")
        if not 0.0 <= self.hand_closure <= 1.0:
            raise TeleopConfigError(HAND_KEY, self.hand_closure, "a closure in [0, 1]")

    def to_action(self) -> dict[str, float]:
        values = (*self.linear, *self.angular, self.hand_closure, *self.base)
        return {key: float(v) for key, v in zip(EE_COMMAND_KEYS, values, strict=True)}

    @classmethod
    def from_action(cls, action: Mapping[str, float]) -> EECommand:
        """Parse a LeRobot action dict; a missing key raises an error naming it."""
        for key in EE_COMMAND_KEYS:
            if key not in action:
                raise TeleopConfigError(f"action[{key!r}]", None, "a float (end-effector command key)")
        v = [float(action[k]) for k in EE_COMMAND_KEYS]
        return cls(tuple(v[0:3]), tuple(v[3:6]), v[6], tuple(v[7:10]))  # type: ignore[arg-type]


def is_ee_command(action: Mapping[str, object]) -> bool:
    """Whether ``action`` is an end-effector command (rather than joint targets)."""
    return any(key in action for key in EE_COMMAND_KEYS)


def ee_command_features() -> dict[str, type]:
    """LeRobot feature spec of the command (every key a float)."""
    return dict.fromkeys(EE_COMMAND_KEYS, float)
