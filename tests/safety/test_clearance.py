"""Signed clearance d to ∂Ω_op: analytic values, sign vs. independent containment, 1-Lipschitz."""

from __future__ import annotations

import math

import numpy as np
import pytest
from _safety_helpers import PROPERTY
from hypothesis import given
from hypothesis import strategies as st

from roboassist_vla.safety import Capsule, Disc, OrientedBox, ProtectedRegion
from roboassist_vla.safety.exceptions import InvalidGeometryError, InvalidSignalError

xy = st.lists(st.floats(-3.0, 3.0), min_size=2, max_size=2).map(np.array)


@st.composite
def shapes(draw: st.DrawFn) -> Disc | OrientedBox | Capsule:
    kind = draw(st.sampled_from(("disc", "box", "capsule")))
    if kind == "disc":
        return Disc(draw(xy), draw(st.floats(0.05, 1.0)))
    if kind == "box":
        half = np.array([draw(st.floats(0.05, 1.0)), draw(st.floats(0.05, 1.0))])
        return OrientedBox(draw(xy), half, draw(st.floats(-math.pi, math.pi)))
    return Capsule(draw(xy), draw(xy), draw(st.floats(0.05, 0.5)))


def _inside(shape: Disc | OrientedBox | Capsule, p: np.ndarray) -> bool:
    """Containment by sampling-free direct tests, independent of the SDF code."""
    if isinstance(shape, Disc):
        return float(np.sum((p - shape.center) ** 2)) <= shape.radius**2
    if isinstance(shape, OrientedBox):
        c, s = math.cos(shape.yaw), math.sin(shape.yaw)
        axes = np.array([[c, s], [-s, c]])
        local = axes @ (p - shape.center)
        return bool(np.all(np.abs(local) <= shape.half_extents))
    ts = np.linspace(0.0, 1.0, 2001)
    axis = shape.a + ts[:, None] * (shape.b - shape.a)
    return bool(np.min(np.linalg.norm(axis - p, axis=1)) <= shape.radius)


@PROPERTY
@given(st.lists(shapes(), min_size=1, max_size=4), xy)
def test_sign_matches_containment(region_shapes: list, p: np.ndarray) -> None:
    d = ProtectedRegion(tuple(region_shapes)).clearance(p)
    if abs(d) > 1e-3:  # away from the boundary, where sampling containment is unambiguous
        assert (d <= 0) == any(_inside(s, p) for s in region_shapes)


@PROPERTY
@given(st.lists(shapes(), min_size=1, max_size=4), xy, xy)
def test_clearance_is_1_lipschitz(region_shapes: list, p: np.ndarray, q: np.ndarray) -> None:
    region = ProtectedRegion(tuple(region_shapes))
    assert abs(region.clearance(p) - region.clearance(q)) <= float(np.linalg.norm(p - q)) + 1e-9


def test_analytic_values() -> None:
    table = OrientedBox(np.array([0.0, 0.0]), np.array([1.0, 0.4]), yaw=math.pi / 2)  # long axis along y
    surgeon = Disc(np.array([1.0, 0.0]), 0.3)
    region = ProtectedRegion((table, surgeon))
    assert region.clearance([2.0, 0.0]) == pytest.approx(0.7)  # to the surgeon disc
    assert region.clearance([-1.4, 0.0]) == pytest.approx(1.0)  # to the table's long side
    assert region.clearance([0.0, 2.0]) == pytest.approx(1.0)  # past the table's end
    assert region.clearance([0.0, 0.0]) == pytest.approx(-0.4)  # inside: negative
    assert region.clearance([1.4, 1.3]) == pytest.approx(math.hypot(1.0, 0.3))  # to the box corner


def test_invalid_region_and_reference() -> None:
    with pytest.raises(InvalidGeometryError, match="shapes"):
        ProtectedRegion(())
    with pytest.raises(InvalidGeometryError, match=r"shapes\[0\]"):
        ProtectedRegion((Capsule(np.zeros(3), np.ones(3), 0.1),))
    with pytest.raises(InvalidGeometryError, match="half_extents"):
        OrientedBox(np.zeros(2), np.array([1.0, 0.0]))
    with pytest.raises(InvalidGeometryError, match=r"Disc\.radius"):
        Disc(np.zeros(2), 0.0)
    region = ProtectedRegion((Disc(np.zeros(2), 1.0),))
    with pytest.raises(InvalidSignalError, match="reference_xy"):
        region.clearance([1.0, 2.0, 3.0])
    assert math.isnan(region.clearance([math.nan, 0.0]))


@PROPERTY
@given(st.lists(shapes(), min_size=1, max_size=4), xy)
def test_float_path_equals_the_vector_sdf(region_shapes: list, p: np.ndarray) -> None:
    # The per-tick clearance works on Python floats; Capsule.signed_distance is the independent numpy
    # closest-point form (shared with the 3-D monitor), the box and disc forms restate their formulas.
    d = ProtectedRegion(tuple(region_shapes)).clearance(p)
    assert d == pytest.approx(min(_vector_sdf(s, p) for s in region_shapes), abs=1e-9)


def _vector_sdf(shape: Disc | OrientedBox | Capsule, p: np.ndarray) -> float:
    if isinstance(shape, Disc):
        return float(np.linalg.norm(p - shape.center)) - shape.radius
    if isinstance(shape, OrientedBox):
        c, s = math.cos(shape.yaw), math.sin(shape.yaw)
        q = np.abs(np.array([[c, s], [-s, c]]) @ (p - shape.center)) - shape.half_extents
        return float(np.linalg.norm(np.maximum(q, 0.0)) + min(q.max(), 0.0))
    return shape.signed_distance(p)
