"""The one source of truth for the order and units of actions and ``observation.state``.

Action (and state) vector, per side in ``arms`` order (left before right):
``[<side> arm: 7 joint position targets, rad, in G1 SDK order (shoulder pitch, roll, yaw, elbow,
wrist roll, pitch, yaw)] + [<side> hand: 6 Inspire actuator position targets, rad (thumb yaw,
thumb flex, index, middle, ring, little); 0 = open, larger = closed]``.

With ``arms="right"`` (the default for the per-skill tasks) that is 13 numbers; ``"both"`` is 26.
``observation.state`` holds the measured positions of the same joints, in the same order (for a
hand: the joint each actuator drives). The workflow environment appends the base pose
(x m, y m, yaw rad) to the state and a base velocity command (vx, vy m/s in the base frame, wz
rad/s) to the end of the action.

Datasets and the LeRobot robot name each element by LeRobot's motor convention
(:meth:`ActionLayout.state_features`, :meth:`ActionLayout.action_features`): one motor per arm joint
and per hand actuator, ``<motor>.pos`` for both its measured position (state; for a hand actuator,
the joint it drives) and its position target (action), as LeRobot's arms do; ``base_x.pos`` etc.
for the base pose and ``base_vx.vel`` etc. for the base velocity command. LeRobot's
``lerobot-rollout`` routes only ``.pos`` / ``.vel`` robot features to a policy and returns the robot
to its start by sending the observed ``.pos`` values as an action. The bare names stay the
simulation's own (MuJoCo joint and actuator names).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

from roboassist_vla.sim.exceptions import ConfigError
from roboassist_vla.sim.hands.inspire import FINGERS
from roboassist_vla.sim.robot import LEFT_ARM_JOINTS, RIGHT_ARM_JOINTS

ArmSelection = Literal["right", "left", "both"]
BASE_COMMAND = ("base_vx", "base_vy", "base_wz")
BASE_STATE = ("base_x", "base_y", "base_yaw")
POSITION_SUFFIX = ".pos"
VELOCITY_SUFFIX = ".vel"


def hand_actuator_names(side: str) -> tuple[str, ...]:
    """The Inspire hand's 6 actuators of ``side``, in command order (as the hand builder names them)."""
    return (f"{side}_hand_thumb_yaw", f"{side}_hand_thumb_flex", *(f"{side}_hand_{f}" for f in FINGERS))


def hand_driven_joint_names(side: str) -> tuple[str, ...]:
    """The joint each hand actuator drives, same order."""
    return (f"{side}_hand_thumb_yaw_joint", f"{side}_hand_thumb_proximal_joint",
            *(f"{side}_hand_{f}_proximal_joint" for f in FINGERS))  # fmt: skip


@dataclass(frozen=True)
class ActionLayout:
    """Names of the action entries (joint/actuator names), derived from ``arms`` and ``base``."""

    arms: ArmSelection = "right"
    base: bool = False

    def __post_init__(self) -> None:
        if self.arms not in ("right", "left", "both"):
            raise ConfigError("env.arms", self.arms, "'right', 'left' or 'both'")

    @property
    def sides(self) -> tuple[str, ...]:
        return ("left", "right") if self.arms == "both" else (self.arms,)

    @property
    def primary_side(self) -> str:
        """The side whose wrist camera is ``wrist`` and whose hand does single-hand tasks."""
        return "right" if self.arms in ("right", "both") else "left"

    def arm_joints(self) -> tuple[str, ...]:
        return tuple(j for s in self.sides for j in (LEFT_ARM_JOINTS if s == "left" else RIGHT_ARM_JOINTS))

    def hand_actuators(self) -> tuple[str, ...]:
        return tuple(a for s in self.sides for a in hand_actuator_names(s))

    def action_names(self) -> tuple[str, ...]:
        return (*self.motor_names(), *(BASE_COMMAND if self.base else ()))

    def state_names(self) -> tuple[str, ...]:
        names: list[str] = []
        for s in self.sides:
            names += [*(LEFT_ARM_JOINTS if s == "left" else RIGHT_ARM_JOINTS), *hand_driven_joint_names(s)]
        return (*names, *(BASE_STATE if self.base else ()))

    def motor_names(self) -> tuple[str, ...]:
        """One name per arm joint and hand actuator (the action's names without the base)."""
        names: list[str] = []
        for s in self.sides:
            names += [*(LEFT_ARM_JOINTS if s == "left" else RIGHT_ARM_JOINTS), *hand_actuator_names(s)]
        return tuple(names)

    def action_features(self) -> tuple[str, ...]:
        """The action's element names in datasets and the LeRobot robot (module docstring)."""
        base = tuple(b + VELOCITY_SUFFIX for b in BASE_COMMAND) if self.base else ()
        return (*(m + POSITION_SUFFIX for m in self.motor_names()), *base)

    def state_features(self) -> tuple[str, ...]:
        """``observation.state``'s element names in datasets and the LeRobot robot (module docstring)."""
        base = tuple(b + POSITION_SUFFIX for b in BASE_STATE) if self.base else ()
        return (*(m + POSITION_SUFFIX for m in self.motor_names()), *base)

    def action_index(self, names: Sequence[str]) -> list[int]:
        """Positions of the entries ``names`` (arm joint, hand actuator or base command names) in the
        action; raises ``KeyError`` naming one this layout does not have."""
        return _positions(self.action_names(), names)

    def state_index(self, names: Sequence[str]) -> list[int]:
        """Positions of the entries ``names`` (joint or base state names) in ``observation.state``."""
        return _positions(self.state_names(), names)

    @property
    def action_dim(self) -> int:
        return len(self.action_names())

    @property
    def state_dim(self) -> int:
        return len(self.state_names())


def _positions(order: Sequence[str], names: Sequence[str]) -> list[int]:
    position = {name: i for i, name in enumerate(order)}
    return [position[name] for name in names]
