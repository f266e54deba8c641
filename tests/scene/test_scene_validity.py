"""The scene-validity predicate on hand-made scenes, and the footprint geometry it rests on."""

import math
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from roboassist_vla.sim.exceptions import ConfigError
from roboassist_vla.sim.hands.inspire import InspireGeometry
from roboassist_vla.sim.scene.objects import OBJECT_CLASSES, footprint_half_extents, object_class
from roboassist_vla.sim.scene.scene_validity import (
    AREA_TOLERANCE_M,
    MIN_TARGET_GAP_M,
    GraspArea,
    Placement,
    check_scene,
    convex_hull,
    footprint_polygon,
    point_polygon_distance,
    polygon_gap,
    world_footprint,
)
from roboassist_vla.sim.scene.tables import TableConfig

TABLE = TableConfig(1.2, 0.6, 0.8, (0.0, 0.0))
CUP = object_class("blue_capped_cup")
BOTTLE = object_class("bottle")
CUP_R = 0.037  # the cap's radius: the cup's widest part, m
BOTTLE_R = 0.033


def _target(cls=CUP, xy=(0.0, 0.0), yaw=0.0, half=(0.04, 0.04), clear_radius=None) -> Placement:
    return Placement(cls, xy, yaw, "sterile_table", TABLE, GraspArea(xy, half, clear_radius))


def _distractor(cls=BOTTLE, xy=(0.2, 0.0), yaw=0.0) -> Placement:
    return Placement(cls, xy, yaw, "sterile_table", TABLE)


def test_the_minimum_gap_is_the_inspire_palm_thickness():
    assert MIN_TARGET_GAP_M == pytest.approx(2 * InspireGeometry().palm_half[1]) == pytest.approx(0.032)


def test_a_touching_distractor_makes_the_scene_invalid_and_says_why():
    touching = CUP_R + BOTTLE_R + 0.002  # 2 mm apart (the polygons' circumscription eats ~1 mm)
    check = check_scene({"blue_capped_cup": _target(), "bottle": _distractor(xy=(touching, 0.0))})
    assert not check.valid
    (problem,) = check.problems
    assert (problem.kind, problem.obj, problem.other) == ("too_close", "blue_capped_cup", "bottle")
    assert 0.0 <= problem.value < 0.002 and problem.limit == MIN_TARGET_GAP_M
    assert "blue_capped_cup" in str(problem) and "bottle" in str(problem) and "32 mm" in str(problem)


def test_a_far_distractor_leaves_the_scene_valid():
    check = check_scene({"blue_capped_cup": _target(), "bottle": _distractor(xy=(0.0, 0.2))})
    assert check.valid and check.problems == ()


def test_distractors_may_touch_each_other_but_not_overlap():
    d = 2 * BOTTLE_R + 0.002
    scene = {"bottle": _distractor(xy=(0.3, 0.0)), "bottle_2": _distractor(xy=(0.3 + d, 0.0))}
    assert check_scene(scene).valid
    scene["bottle_2"] = _distractor(xy=(0.3 + d - 0.02, 0.0))
    (problem,) = check_scene(scene).problems
    assert problem.kind == "overlap" and problem.value < -0.015 and "overlaps" in str(problem)


def test_an_overlap_with_the_target_names_the_target_first():
    scene = {"bottle": _distractor(xy=(0.05, 0.0)), "blue_capped_cup": _target()}
    (problem,) = check_scene(scene).problems
    assert (problem.kind, problem.obj, problem.other) == ("overlap", "blue_capped_cup", "bottle")


def test_an_object_over_the_table_edge_is_off_the_table():
    edge = TABLE.half_extents[1]
    scene = {"blue_capped_cup": _target(), "bottle": _distractor(xy=(0.3, edge - 0.02))}
    (problem,) = check_scene(scene).problems
    assert problem.kind == "off_table" and problem.obj == "bottle" and problem.other == "sterile_table"
    assert problem.value == pytest.approx(BOTTLE_R - 0.02, abs=0.002)


def test_a_target_outside_its_grasp_area_is_reported():
    target = Placement(CUP, (0.1, 0.0), 0.0, "sterile_table", TABLE, GraspArea((0.0, 0.0), (0.04, 0.04)))
    (problem,) = check_scene({"blue_capped_cup": target}).problems
    assert problem.kind == "outside_area" and problem.value == pytest.approx(0.06)
    nudged = replace(
        target, xy=(0.04 + AREA_TOLERANCE_M - 1e-4, 0.0)
    )  # where the table-edge clamp may push it
    assert check_scene({"blue_capped_cup": nudged}).valid


def test_a_two_hand_target_keeps_its_clear_disc():
    box = _target(object_class("aluminum_box"), half=(0.01, 0.03), clear_radius=0.28)
    scene = {"aluminum_box": box, "bottle": _distractor(xy=(0.25, 0.0))}
    kinds = {p.kind for p in check_scene(scene).problems}
    assert kinds == {"in_clear_disc"}
    scene["bottle"] = _distractor(xy=(0.28 + BOTTLE_R + 0.002, 0.0))
    assert check_scene(scene).valid


def test_every_problem_is_reported_not_just_the_first():
    scene = {
        "blue_capped_cup": _target(),
        "bottle": _distractor(xy=(0.08, 0.0)),
        "gauze": _distractor(object_class("gauze"), xy=(0.0, -0.09)),
        "syringe": _distractor(object_class("syringe"), xy=(-0.59, 0.2)),
    }
    kinds = sorted((p.kind, p.obj, p.other) for p in check_scene(scene).problems)
    assert kinds == [("off_table", "syringe", "sterile_table"), ("too_close", "blue_capped_cup", "bottle"),
                     ("too_close", "blue_capped_cup", "gauze")]  # fmt: skip


def test_a_negative_gap_is_refused_by_name():
    with pytest.raises(ConfigError, match=r"scene\.min_gap"):
        check_scene({"blue_capped_cup": _target()}, min_gap=-0.01)


@pytest.mark.parametrize("name", list(OBJECT_CLASSES))
def test_a_footprint_spans_exactly_the_parts_bounding_box(name):
    cls = OBJECT_CLASSES[name]
    poly = footprint_polygon(cls)
    hx, hy = footprint_half_extents(cls)
    # Round parts are circumscribed 16-gons: at most 1/cos(pi/16) - 1 (2 %) beyond the true outline.
    np.testing.assert_allclose(np.abs(poly).max(axis=0), [hx, hy], rtol=0.02, atol=1e-9)
    assert _is_ccw_convex(poly)


def _is_ccw_convex(poly: np.ndarray) -> bool:
    e = np.roll(poly, -1, axis=0) - poly
    cross = e[:, 0] * np.roll(e, -1, axis=0)[:, 1] - e[:, 1] * np.roll(e, -1, axis=0)[:, 0]
    return bool(np.all(cross > 0))


_coord = st.floats(-0.3, 0.3, allow_nan=False)
_yaw = st.floats(-math.pi, math.pi, allow_nan=False)
_names = st.sampled_from(list(OBJECT_CLASSES))


@settings(max_examples=200, deadline=None)
@given(a=_names, b=_names, xa=_coord, ya=_coord, xb=_coord, yb=_coord, ta=_yaw, tb=_yaw)
def test_the_gap_is_symmetric_and_agrees_with_the_vertices(a, b, xa, ya, xb, yb, ta, tb):
    pa = world_footprint(_distractor(OBJECT_CLASSES[a], (xa, ya), ta))
    pb = world_footprint(_distractor(OBJECT_CLASSES[b], (xb, yb), tb))
    gap = polygon_gap(pa, pb)
    assert gap == pytest.approx(polygon_gap(pb, pa), abs=1e-12)
    if gap > 0:  # apart: no vertex of one lies in the other, and the nearest vertex pair is no closer
        assert all(point_polygon_distance(v, pb) >= gap - 1e-12 for v in pa)
        assert np.min(np.linalg.norm(pa[:, None] - pb[None], axis=2)) >= gap - 1e-12
    else:  # overlapping or touching: the centroid of one lies no further than its own size from the other
        assert point_polygon_distance(pa.mean(axis=0), pb) <= np.ptp(pa, axis=0).max() + 1e-12


@settings(max_examples=200, deadline=None)
@given(a=_names, b=_names, xb=_coord, yb=_coord, ta=_yaw, tb=_yaw, dx=_coord, dy=_coord)
def test_the_gap_changes_no_faster_than_the_objects_move(a, b, xb, yb, ta, tb, dx, dy):
    """Apart or overlapping, shifting one footprint by v changes the gap by at most |v|."""
    pa = world_footprint(_distractor(OBJECT_CLASSES[a], (0.0, 0.0), ta))
    pb = world_footprint(_distractor(OBJECT_CLASSES[b], (xb, yb), tb))
    shifted = polygon_gap(pa, pb + np.array([dx, dy]))
    assert abs(shifted - polygon_gap(pa, pb)) <= math.hypot(dx, dy) + 1e-9


@settings(max_examples=200, deadline=None)
@given(d=st.floats(0.0, 0.2), angle=_yaw)
def test_two_upright_cylinders_are_their_centre_distance_minus_the_radii_apart(d, angle):
    """Bottle and cup are round: their gap is the distance of the centres less the radii, to within the
    polygons' circumscription (<= 2 % of each radius)."""
    direction = np.array([math.cos(angle), math.sin(angle)])
    centre = (CUP_R + BOTTLE_R + d) * direction
    gap = polygon_gap(world_footprint(_target()), world_footprint(_distractor(xy=tuple(centre))))
    assert d - 0.02 * (CUP_R + BOTTLE_R) - 1e-9 <= gap <= d + 1e-9


@settings(max_examples=100, deadline=None)
@given(dx=_coord, dy=_coord, yaw=_yaw)
def test_validity_does_not_depend_on_where_the_scene_is_or_how_it_is_turned(dx, dy, yaw):
    """Turning and shifting the whole scene (table, objects, area) keeps its problems and gaps."""
    c, s = math.cos(yaw), math.sin(yaw)

    def move(xy):
        return (c * xy[0] - s * xy[1] + dx, s * xy[0] + c * xy[1] + dy)

    table = TableConfig(1.2, 0.6, 0.8, move((0.0, 0.0)), yaw)
    base = {"blue_capped_cup": ((0.0, 0.0), 0.3), "bottle": ((0.085, 0.02), 0.0), "gauze": ((0.4, 0.2), 1.0)}

    def scene(move_xy, tab, turn):
        out = {}
        for name, (xy, t) in base.items():
            area = GraspArea(move_xy(xy), (0.04, 0.04)) if name == "blue_capped_cup" else None
            out[name] = Placement(object_class(name), move_xy(xy), t + turn, "sterile_table", tab, area)
        return out

    plain = check_scene(scene(lambda xy: xy, TABLE, 0.0))
    moved = check_scene(scene(move, table, yaw))
    assert [(p.kind, p.obj, p.other) for p in plain.problems] == [
        (p.kind, p.obj, p.other) for p in moved.problems
    ]
    for p, q in zip(plain.problems, moved.problems, strict=True):
        assert p.value == pytest.approx(q.value, abs=1e-9)


def test_the_hull_drops_inner_and_collinear_points():
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0], [0.5, 0.5]], float)
    np.testing.assert_array_equal(convex_hull(square), [[0, 0], [1, 0], [1, 1], [0, 1]])
