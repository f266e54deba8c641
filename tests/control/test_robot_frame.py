"""The robot frame: at the pelvis, gravity-aligned, heading of the pelvis x axis."""

import math

import mink
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from roboassist_vla.control import heading_frame

angles = st.floats(min_value=-0.5, max_value=0.5, allow_nan=False)
yaws = st.floats(min_value=-math.pi, max_value=math.pi, allow_nan=False)
coords = st.floats(min_value=-5.0, max_value=5.0, allow_nan=False)


def pelvis(yaw: float, pitch: float, roll: float, position: tuple[float, float, float]) -> mink.SE3:
    rotation = mink.SO3.from_rpy_radians(roll, pitch, yaw)
    return mink.SE3.from_rotation_and_translation(rotation, np.asarray(position))


@settings(max_examples=200, deadline=None)
@given(yaws, angles, angles, st.tuples(coords, coords, coords))
def test_the_robot_frame_is_upright_at_the_pelvis_with_its_heading(yaw, pitch, roll, position):
    pose = pelvis(yaw, pitch, roll, position)
    frame = heading_frame(pose)
    axes = frame.rotation().as_matrix()
    np.testing.assert_allclose(frame.translation(), position, atol=1e-12)
    np.testing.assert_allclose(axes[:, 2], [0.0, 0.0, 1.0], atol=1e-12)  # z up against gravity
    x = pose.rotation().as_matrix()[:, 0]
    horizontal = np.array([x[0], x[1], 0.0]) / math.hypot(x[0], x[1])
    np.testing.assert_allclose(axes[:, 0], horizontal, atol=1e-9)  # the pelvis heading


@settings(max_examples=100, deadline=None)
@given(yaws, st.tuples(coords, coords, coords))
def test_a_level_pelvis_is_its_own_robot_frame(yaw, position):
    """The fixed-base tasks hold the pelvis level: their robot frame (and every recorded dataset made
    in it) is unchanged."""
    pose = pelvis(yaw, 0.0, 0.0, position)
    np.testing.assert_allclose((pose.inverse() @ heading_frame(pose)).log(), np.zeros(6), atol=1e-12)
