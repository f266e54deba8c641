"""Start states with an object already in a robot hand, established by physics.

The place and handover tasks start where a pick ends. The object is carried lying on the open,
palm-up hand (forearm level, wrist rolled a quarter turn), resting there under gravity and friction
alone: no weld, no kinematic attachment. Releasing it means tilting or withdrawing the hand, which
the success predicates see as the end of hand contact. Only the classes that rest stably on the
Inspire palm (9 x 7 cm) are supported; the others need a finger grasp, which belongs to the
grasp experts. Lengths in metres, angles in radians, times in seconds.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from roboassist_vla.sim.exceptions import ConfigError
from roboassist_vla.sim.hands.base import palm_normal_sign
from roboassist_vla.sim.hands.inspire import InspireGeometry

if TYPE_CHECKING:
    from roboassist_vla.envs.base import RoboAssistEnv

# Classes that rest on the palm (measured: < 1 cm drift over 2 s with the arm held).
IN_HAND_CLASSES: tuple[str, ...] = ("gauze", "blue_capped_cup", "syringe", "surgical_instrument")
# Upper arm slightly forward, forearm level, palm up, at ~0.9 m.
_CARRY_ANGLES = {"shoulder_pitch_joint": -0.1, "elbow_joint": 0.09}
_SETTLE_S = 0.3


def check_in_hand_class(name: str, field: str) -> None:
    if name not in IN_HAND_CLASSES:
        raise ConfigError(field, name, f"a class with an in-hand start: one of {list(IN_HAND_CLASSES)}")


def carry_pose(side: str) -> dict[str, float]:
    """Joint angles of the palm-up carrying posture of ``side``'s arm."""
    roll = palm_normal_sign(side) * math.pi / 2.0  # type: ignore[arg-type]
    return {**{f"{side}_{j}": a for j, a in _CARRY_ANGLES.items()}, f"{side}_wrist_roll_joint": roll}


def put_on_palm(env: RoboAssistEnv, name: str, side: str) -> None:
    """Move ``side``'s arm to :func:`carry_pose`, lay the object of class ``name`` on the palm and let it
    settle under gravity."""
    m, d = env.model, env.data
    for joint, angle in carry_pose(side).items():
        d.qpos[m.jnt_qposadr[m.joint(joint).id]] = angle
        env.pd.targets[env.pd.joint_index[joint]] = angle
    mujoco.mj_forward(m, d)
    palm = d.geom(f"{side}_hand_palm_geom")
    normal = palm.xmat.reshape(3, 3)[:, 1] * palm_normal_sign(side)  # type: ignore[arg-type]
    obj = env.scene.objects[name]
    surface = palm.xpos + normal * InspireGeometry().palm_half[1]
    center = surface + np.array([0.0, 0.0, obj.cls.rest_height + 0.002])
    yaw = math.atan2(palm.xmat[3], palm.xmat[0])  # the object's x along the palm's long axis
    adr = m.jnt_qposadr[m.joint(obj.joint).id]
    d.qpos[adr : adr + 7] = [*center, math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]
    d.qvel[m.jnt_dofadr[m.joint(obj.joint).id] :][:6] = 0.0
    mujoco.mj_forward(m, d)
    env._simulate(round(_SETTLE_S / m.opt.timestep))
    env.time = 0.0
