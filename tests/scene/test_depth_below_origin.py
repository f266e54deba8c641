"""A held object's lowest point below its origin (the handover expert's underside), per orientation."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from roboassist_vla.sim.scene.objects import OBJECT_CLASSES, depth_below_origin


def _rotation(axis: tuple[float, float, float], angle: float) -> np.ndarray:
    quat = np.zeros(4)
    mujoco.mju_axisAngle2Quat(quat, np.asarray(axis, dtype=float), angle)
    mat = np.zeros(9)
    mujoco.mju_quat2Mat(mat, quat)
    return mat.reshape(3, 3)


@pytest.mark.parametrize("name", sorted(OBJECT_CLASSES))
def test_resting_in_its_natural_pose_it_is_the_rest_height(name: str) -> None:
    cls = OBJECT_CLASSES[name]
    assert depth_below_origin(cls, np.eye(3)) == pytest.approx(cls.rest_height, abs=1e-9)


def test_a_gauze_on_its_edge_hangs_half_its_width_below_its_origin() -> None:
    # The 10 x 10 cm pad turned 90 degrees about its x axis, as the raked gauze is carried.
    gauze = OBJECT_CLASSES["gauze"]
    assert depth_below_origin(gauze, _rotation((1.0, 0.0, 0.0), math.pi / 2)) == pytest.approx(0.05, abs=1e-9)


@settings(max_examples=60, deadline=None)
@given(name=st.sampled_from(sorted(OBJECT_CLASSES)), yaw=st.floats(-math.pi, math.pi))
def test_a_turn_about_the_vertical_does_not_change_it(name: str, yaw: float) -> None:
    cls = OBJECT_CLASSES[name]
    turned = depth_below_origin(cls, _rotation((0.0, 0.0, 1.0), yaw))
    assert turned == pytest.approx(depth_below_origin(cls, np.eye(3)), abs=1e-9)


def _corners_depth(cls, rotation: np.ndarray) -> float:
    """The oracle: the lowest of the 8 corners of every part's bounding box, enumerated."""
    lowest = 0.0
    for part in cls.parts:
        s = part.size
        half = s if part.type == mujoco.mjtGeom.mjGEOM_BOX else (s[0], s[0], s[-1])
        part_rot = np.zeros(9)
        mujoco.mju_quat2Mat(part_rot, np.asarray(part.quat, dtype=float))
        for signs in np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).T.reshape(-1, 3):
            corner = part_rot.reshape(3, 3) @ (signs * np.asarray(half[:3])) + np.asarray(part.pos)
            lowest = min(lowest, float((rotation @ corner)[2]))
    return -lowest


@settings(max_examples=100, deadline=None)
@given(
    name=st.sampled_from(sorted(OBJECT_CLASSES)),
    axis=st.tuples(*[st.floats(-1.0, 1.0)] * 3).filter(lambda a: np.linalg.norm(a) > 0.1),
    angle=st.floats(-math.pi, math.pi),
)
def test_it_is_the_lowest_corner_of_the_parts_in_any_orientation(name, axis, angle) -> None:
    cls = OBJECT_CLASSES[name]
    rotation = _rotation(axis, angle)
    assert depth_below_origin(cls, rotation) == pytest.approx(_corners_depth(cls, rotation), abs=1e-9)
