"""The robot frame (:mod:`~roboassist_vla.control.robot_frame`) read from ``data``, for experts that
read privileged world poses, and world poses expressed in it. Lengths in metres.
"""

from __future__ import annotations

import mink
import mujoco
import numpy as np

from roboassist_vla.control.robot_frame import heading_frame


def robot_frame_pose(data: mujoco.MjData) -> mink.SE3:
    """World pose of the robot frame: at the pelvis (a mocap body in the per-skill tasks, the free
    base of the walking G1: either way its pose lives in ``data``), gravity-aligned."""
    body = data.body("pelvis")
    return heading_frame(mink.SE3.from_rotation_and_translation(mink.SO3(body.xquat), body.xpos))


def in_robot_frame(data: mujoco.MjData, pose7: np.ndarray) -> mink.SE3:
    """A world (position, wxyz) 7-vector as a pose in the robot frame."""
    pose7 = np.asarray(pose7, dtype=float)
    return robot_frame_pose(data).inverse() @ mink.SE3.from_rotation_and_translation(
        mink.SO3(pose7[3:7]), pose7[:3]
    )
