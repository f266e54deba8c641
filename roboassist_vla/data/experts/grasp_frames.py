"""The robot frame of the fixed-base tasks, for experts that read privileged world poses: the pelvis
pose from ``data`` and world poses expressed in it. Lengths in metres.
"""

from __future__ import annotations

import mink
import mujoco
import numpy as np


def pelvis_pose(data: mujoco.MjData) -> mink.SE3:
    """World pose of the robot frame (the pelvis is a mocap body: its pose lives in ``data``)."""
    body = data.body("pelvis")
    return mink.SE3.from_rotation_and_translation(mink.SO3(body.xquat), body.xpos)


def in_robot_frame(data: mujoco.MjData, pose7: np.ndarray) -> mink.SE3:
    """A world (position, wxyz) 7-vector as a pose in the robot frame."""
    pose7 = np.asarray(pose7, dtype=float)
    return pelvis_pose(data).inverse() @ mink.SE3.from_rotation_and_translation(
        mink.SO3(pose7[3:7]), pose7[:3]
    )
