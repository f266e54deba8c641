"""Closest points between segments and capsule distances against brute force."""

from __future__ import annotations

import numpy as np
import pytest
from _safety_helpers import PROPERTY
from hypothesis import given
from hypothesis import strategies as st

from roboassist_vla.safety import Capsule
from roboassist_vla.safety.exceptions import InvalidGeometryError
from roboassist_vla.safety.geometry import capsule_distance, closest_points_between_segments

coord = st.floats(-2.0, 2.0)
point3 = st.lists(coord, min_size=3, max_size=3).map(np.array)

_S = np.linspace(0.0, 1.0, 201)


def _brute_force(p0: np.ndarray, p1: np.ndarray, q0: np.ndarray, q1: np.ndarray) -> float:
    ps = p0 + _S[:, None] * (p1 - p0)
    qs = q0 + _S[:, None] * (q1 - q0)
    return float(np.min(np.linalg.norm(ps[:, None, :] - qs[None, :, :], axis=2)))


@PROPERTY
@given(point3, point3, point3, point3, st.booleans())
def test_segment_distance_matches_brute_force(p0, p1, q0, q1, parallel: bool) -> None:
    if parallel:
        q1 = q0 + 0.5 * (p1 - p0)  # parallel segments take the degenerate branch
    cp, cq = closest_points_between_segments(p0, p1, q0, q1)
    exact = float(np.linalg.norm(cp - cq))
    # The grid overestimates by at most half a step of each segment's length.
    slack = 0.5 * (np.linalg.norm(p1 - p0) + np.linalg.norm(q1 - q0)) / 200 + 1e-6
    brute = _brute_force(p0, p1, q0, q1)
    assert exact <= brute + 1e-6  # sub-µm segments are treated as points (documented)
    assert brute - exact <= slack


def test_capsule_distance_and_sign() -> None:
    a = Capsule(np.zeros(3), np.array([1.0, 0.0, 0.0]), 0.1)
    b = Capsule(np.array([0.5, 1.0, 0.0]), np.array([0.5, 2.0, 0.0]), 0.2)
    d, _, _ = capsule_distance(a, b)
    assert d == pytest.approx(0.7)
    c = Capsule(np.array([0.5, 0.2, 0.0]), np.array([0.5, 0.2, 0.0]), 0.2)
    assert capsule_distance(a, c)[0] == pytest.approx(-0.1)  # overlap depth along the line


def test_capsule_validation() -> None:
    with pytest.raises(InvalidGeometryError, match=r"Capsule\.radius"):
        Capsule(np.zeros(3), np.ones(3), -0.1)
    with pytest.raises(InvalidGeometryError, match=r"Capsule\.b"):
        Capsule(np.zeros(3), np.ones(2), 0.1)
    with pytest.raises(InvalidGeometryError, match="dim"):
        capsule_distance(Capsule(np.zeros(3), np.ones(3), 0.1), Capsule(np.zeros(2), np.ones(2), 0.1))
