"""What every hand model provides to the robot builder.

A hand is a swappable part of the robot model: a function that adds bodies, joints, actuators and
sites under a wrist body of an :class:`mujoco.MjSpec` and reports their names. The wrist frame is
the G1 ``<side>_wrist_yaw_link`` frame: at the G1 zero pose (elbow bent 90 degrees) +x points along
the forearm toward the fingers, +z up, and the palm faces the body's midline (-y for the left
hand, +y for the right).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, Protocol

import mujoco

Side = Literal["left", "right"]


@dataclass(frozen=True)
class HandModel:
    """Names of what a hand builder added for one side.

    Attributes:
        side: ``"left"`` or ``"right"``.
        actuators: actuator names in command order (empty for a passive hand).
        joints: every hand joint, driven or coupled.
        palm_site: site at the grasp centre, 2 cm off the palm surface (manipulation target).
        fingertip_sites: one site per fingertip, thumb first.
        geoms: the colliding geoms of the hand (for contact queries such as "held by the hand").
    """

    side: Side
    actuators: tuple[str, ...]
    joints: tuple[str, ...]
    palm_site: str
    fingertip_sites: tuple[str, ...]
    geoms: tuple[str, ...]


class HandBuilder(Protocol):
    def __call__(self, spec: mujoco.MjSpec, wrist: mujoco.MjsBody, side: Side) -> HandModel: ...


def palm_normal_sign(side: Side) -> float:
    """Sign of the wrist-frame y axis the palm faces: the palm faces the body's midline."""
    return -1.0 if side == "left" else 1.0
