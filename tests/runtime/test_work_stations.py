"""Work stations: the grasp station slides along the table edge to the object as it lies and turns for
the instrument's carrying grasp; an object's own row spot as a place target (property-tested)."""

from __future__ import annotations

import math

import mink
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from roboassist_vla.envs.tasks import GRASP_SPAWN
from roboassist_vla.grasping.styles import GRASP_STYLES, style_for
from roboassist_vla.runtime.work_stations import (
    CARRY_GRASP,
    GRASP_TURN_MARGIN,
    GRASP_TURN_RANGE,
    ROW_SPACING_M,
    grasp_heading,
    grasp_station,
    return_area,
    row_point,
)
from roboassist_vla.sim.scene.tables import TableConfig


def _local(station, xy: np.ndarray) -> np.ndarray:
    """``xy`` (world) as (forward, left) of ``station``."""
    c, s = math.cos(station.yaw), math.sin(station.yaw)
    d = np.asarray(xy) - (station.x, station.y)
    return np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1]])


@settings(max_examples=60, deadline=None)
@given(
    yaw=st.floats(-math.pi, math.pi),
    along=st.floats(-0.4, 0.4),
    offset=st.tuples(st.floats(-0.1, 0.1), st.floats(-0.1, 0.1)),
)
def test_station_follows_the_object_along_the_edge_only(yaw, along, offset):
    table = TableConfig(1.2, 0.6, 0.8, (-2.6, 0.3), yaw=yaw)
    nominal = grasp_station(table, "syringe", along)
    point = row_point(table, "syringe", along)
    # An object lying off its row point: `offset` along the table's x (the edge) and y (depth).
    edge, depth = np.array([math.cos(yaw), math.sin(yaw)]), np.array([-math.sin(yaw), math.cos(yaw)])
    lies_at = point + offset[0] * edge + offset[1] * depth
    moved = grasp_station(table, "syringe", along, lies_at)
    seen = _local(moved, lies_at)
    # Sideways it lies where the grasp task spawns its target; its depth offset is kept.
    assert abs(seen[1] - GRASP_SPAWN[1]) < 1e-9
    assert abs(seen[0] - (_local(nominal, lies_at)[0])) < 1e-9
    assert moved.yaw == nominal.yaw
    # Without the object's pose the station is the row's.
    assert np.allclose(_local(nominal, point), GRASP_SPAWN)


def test_two_hand_station_is_docked_as_before():
    table = TableConfig(1.2, 0.6, 0.8, (-2.6, 0.0))
    assert grasp_station(table, "aluminum_box", 0.5, np.array([-2.0, 0.2])) == grasp_station(
        table, "aluminum_box", 0.5
    )


def test_return_area_is_the_objects_own_row_spot_inside_half_the_spacing():
    table = TableConfig(1.2, 0.6, 0.8, (-2.6, 0.0))
    area = return_area(table, "gauze", 0.24)
    assert np.allclose(area.center, row_point(table, "gauze", 0.24))
    assert area.yaw == table.yaw
    # Neighbouring spots (ROW_SPACING_M apart along the edge) do not overlap.
    assert 2.0 * area.half_extents[0] <= ROW_SPACING_M


@settings(max_examples=120, deadline=None)
@given(object_yaw=st.floats(-math.pi, math.pi), facing=st.floats(-math.pi, math.pi))
def test_grasp_heading_turns_the_base_for_the_carrying_grasp_within_its_range(object_yaw, facing):
    heading = grasp_heading("surgical_instrument", object_yaw, facing)
    turn = math.remainder(heading - facing, 2.0 * math.pi)
    low, high = GRASP_TURN_RANGE
    assert low - 1e-9 <= turn <= high + 1e-9
    primary, want = GRASP_STYLES["surgical_instrument"], CARRY_GRASP["surgical_instrument"]

    def chosen(h: float):
        return style_for(primary, mink.SE3.from_rotation(mink.SO3.from_z_radians(object_yaw - h)))

    if turn != 0.0:  # a turn is only taken where it gives the carrying grasp, with its margin
        assert all(chosen(heading + m) is want for m in (-GRASP_TURN_MARGIN, 0.0, GRASP_TURN_MARGIN))
    elif chosen(facing) is not want:  # no turn: then none in the range would have done
        for t in np.arange(low, high + 1e-9, math.radians(5.0)):
            h = facing + float(t)
            assert not all(chosen(h + m) is want for m in (-GRASP_TURN_MARGIN, 0.0, GRASP_TURN_MARGIN))


def test_other_classes_keep_facing_the_table():
    assert grasp_heading("gauze", 1.0, 0.3) == 0.3
    assert grasp_heading("syringe", -2.0, 0.3) == 0.3
