"""The robot frame: where every palm target, IK solve and expert pose is expressed.

Origin at the pelvis, x forward along the pelvis heading, y left, z **up against gravity** (m). It is
the pelvis frame with its roll and pitch taken out. On a fixed (mocap) pelvis the two are the same
frame; on the walking G1 the balanced pelvis pitches and rolls by 1-2 degrees as it stands and as the
arm reaches, and in the pelvis frame every offset an expert states as "up" or "down" (a lift, a press
onto the table, a palm held face down) would tilt with it: 0.45 m ahead of the pelvis, 1.5 degrees of
pitch put the gauze rake's hook ~1 cm above where it was aimed, over the gauze instead of behind it
(measured on the deployment's sterile table; the fixed-base tasks never pitch).

:func:`robot_frame_pose` reads the frame from ``data`` (for the envs' held starts and the experts,
which read privileged world poses); :func:`in_robot_frame` states a world pose in it.
"""

from __future__ import annotations

import math

import mink
import mujoco
import numpy as np


def heading_frame(pelvis: mink.SE3) -> mink.SE3:
    """The robot frame of a pelvis at world pose ``pelvis``: same origin, rotated about world z only,
    by the heading of the pelvis x axis (its projection on the horizontal plane)."""
    x_axis = pelvis.rotation().as_matrix()[:, 0]
    yaw = math.atan2(float(x_axis[1]), float(x_axis[0]))
    rotation = mink.SO3.from_z_radians(yaw)
    return mink.SE3.from_rotation_and_translation(rotation, np.asarray(pelvis.translation(), dtype=float))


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
