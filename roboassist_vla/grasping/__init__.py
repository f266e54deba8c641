"""Grasp knowledge: how each object class is held by the Inspire hands, shared by the envs' held
starts and the scripted experts (so the envs need nothing of ``data/experts``).

* :mod:`.styles` - one-hand classes: :class:`GraspStyle` per class (:data:`GRASP_STYLES`), the palm's
  grasp pose for an object pose (:func:`grasp_palm_pose`), the alternate grasp by object turn
  (:func:`style_for`).
* :mod:`.bimanual_styles` - two-hand classes: :class:`BimanualGraspStyle` per class
  (:data:`BIMANUAL_STYLES`), both palms' poses (:func:`bimanual_palm_poses`), the carry posture the
  IK is pulled toward (:data:`CARRY_POSTURE`).

Poses in the robot frame (:mod:`roboassist_vla.control.robot_frame`), lengths in metres, angles in radians.
"""

from roboassist_vla.grasping.bimanual_styles import (
    BIMANUAL_STYLES,
    CARRY_POSTURE,
    BimanualGraspStyle,
    bimanual_palm_poses,
)
from roboassist_vla.grasping.styles import GRASP_STYLES, GraspStyle, grasp_palm_pose, style_for

__all__ = [
    "BIMANUAL_STYLES",
    "CARRY_POSTURE",
    "GRASP_STYLES",
    "BimanualGraspStyle",
    "GraspStyle",
    "bimanual_palm_poses",
    "grasp_palm_pose",
    "style_for",
]
