"""The two-palm command of the end-effector teleoperators (``teleop.palms="two"``) and its palm modes.

One device drives both palms of a two-hand class (the aluminium box, the surgical drape) through a
**palm mode** that the operator switches with a mode key (keyboard ``m``, gamepad ``button_mode``),
cycling :data:`PALM_MODES` in order:

- ``both``: the motion keys move the two palms together, as one would carry a box: the same linear
  velocity for both (the pair translates), the right palm turns as commanded and the left palm by the
  mirror image across the robot's sagittal (x-z) plane (the pair turns symmetrically: yaw swings both
  fingertips in or out, pitch tips both down); the squeeze keys drive each palm toward the other along
  the robot's y axis (a squeeze of the drape's end faces, or the box's handles closing in).
- ``left`` / ``right``: only that palm moves (as the one-palm teleop moves its palm); the other holds.
  The squeeze keys move the active palm toward (or away from) the other one.

Hand closure is per hand: the keyboard closes the hands the mode drives, a gamepad's left and right
triggers close the left and right hand.

As a LeRobot action (a flat dict of floats, :data:`BIMANUAL_COMMAND_KEYS`): each palm's
:mod:`~.ee_command` keys prefixed with its side (``left.ee.vx`` ... ``left.hand.closure``,
``right.ee.vx`` ...; m/s and rad/s in the robot (pelvis) frame: x forward, y left, z up), then the
base velocity ``base.vx, base.vy, base.wz``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from roboassist_vla.teleoperators.ee_command import (
    BASE_KEYS,
    EE_ANGULAR_KEYS,
    EE_LINEAR_KEYS,
    HAND_KEY,
    EECommand,
)
from roboassist_vla.teleoperators.exceptions import TeleopConfigError

SIDES = ("left", "right")
# The order the mode key cycles through; the first is the default start mode.
PALM_MODES = ("both", "left", "right")
PALM_KEYS = (*EE_LINEAR_KEYS, *EE_ANGULAR_KEYS, HAND_KEY)
SIDE_PALM_KEYS = tuple(f"{s}.{k}" for s in SIDES for k in PALM_KEYS)
BIMANUAL_COMMAND_KEYS: tuple[str, ...] = (*SIDE_PALM_KEYS, *BASE_KEYS)
Vector = tuple[float, float, float]


@dataclass(frozen=True)
class BimanualEECommand:
    """One command for both palms: each palm's velocity and hand closure (its ``base`` unused) and
    the base velocity (units: see the module docstring)."""

    left: EECommand = field(default_factory=EECommand)
    right: EECommand = field(default_factory=EECommand)
    base: Vector = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        EECommand(base=self.base)  # the same check as a one-palm command's base, naming the field

    def palm(self, side: str) -> EECommand:
        """The command of ``side``'s palm."""
        if side not in SIDES:
            raise TeleopConfigError("side", side, f"one of {list(SIDES)}")
        return self.left if side == "left" else self.right

    def to_action(self) -> dict[str, float]:
        action: dict[str, float] = {}
        for side in SIDES:
            one = self.palm(side).to_action()
            action.update({f"{side}.{key}": one[key] for key in PALM_KEYS})
        action.update({key: float(v) for key, v in zip(BASE_KEYS, self.base, strict=True)})
        return action

    @classmethod
    def from_action(cls, action: Mapping[str, float]) -> BimanualEECommand:
        """Parse a LeRobot action dict; a missing key raises an error naming it."""
        for key in BIMANUAL_COMMAND_KEYS:
            if key not in action:
                raise TeleopConfigError(f"action[{key!r}]", None, "a float (two-palm command key)")
        palms = {}
        for side in SIDES:
            v = [float(action[f"{side}.{key}"]) for key in PALM_KEYS]
            palms[side] = EECommand(tuple(v[0:3]), tuple(v[3:6]), v[6])  # type: ignore[arg-type]
        base = tuple(float(action[key]) for key in BASE_KEYS)
        return cls(palms["left"], palms["right"], base)  # type: ignore[arg-type]


def is_bimanual_command(action: Mapping[str, object]) -> bool:
    """Whether ``action`` is a two-palm command (rather than a one-palm one or joint targets)."""
    return any(key in action for key in SIDE_PALM_KEYS)


def bimanual_command_features() -> dict[str, type]:
    """LeRobot feature spec of the two-palm command (every key a float)."""
    return dict.fromkeys(BIMANUAL_COMMAND_KEYS, float)


def check_palm_mode(mode: str, field: str = "teleop.mode") -> str:
    """``mode`` if it is a palm mode, else a one-line :class:`TeleopConfigError` naming ``field``."""
    if mode not in PALM_MODES:
        raise TeleopConfigError(field, mode, f"one of {list(PALM_MODES)}")
    return mode


def next_mode(mode: str) -> str:
    """The mode a press of the mode key switches ``mode`` to (:data:`PALM_MODES`, cyclically)."""
    return PALM_MODES[(PALM_MODES.index(check_palm_mode(mode)) + 1) % len(PALM_MODES)]


def mode_sides(mode: str) -> tuple[str, ...]:
    """The palms (and hands) ``mode`` drives."""
    return SIDES if check_palm_mode(mode) == "both" else (mode,)


def mirrored(angular: Vector) -> Vector:
    """An angular velocity mirrored across the robot's x-z plane (a pseudovector: y kept, x and z
    negated), so the left palm turns as the mirror image of the right one."""
    return (-angular[0], angular[1], -angular[2])


def palm_mode_command(
    mode: str,
    linear: Vector,
    angular: Vector,
    squeeze: float,
    closure: Mapping[str, float],
    base: Vector = (0.0, 0.0, 0.0),
) -> BimanualEECommand:
    """The two-palm command of one device reading in ``mode`` (see the module docstring).

    Args:
        mode: a palm mode (:data:`PALM_MODES`).
        linear, angular: the motion keys' palm velocity, m/s and rad/s, robot frame.
        squeeze: each driven palm's speed toward the other palm along y, m/s (negative: apart).
        closure: side -> hand closure in [0, 1].
        base: the base velocity (m/s, m/s, rad/s).
    """
    zero: Vector = (0.0, 0.0, 0.0)
    palms: dict[str, EECommand] = {}
    for side in SIDES:
        driven = side in mode_sides(mode)
        toward = -1.0 if side == "left" else 1.0  # the left palm is at +y, the right at -y
        move: Vector = (linear[0], linear[1] + toward * squeeze, linear[2]) if driven else zero
        turn = (mirrored(angular) if mode == "both" and side == "left" else angular) if driven else zero
        palms[side] = EECommand(move, turn, float(closure[side]))
    return BimanualEECommand(palms["left"], palms["right"], base)
