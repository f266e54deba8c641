"""Where the deployment puts things and where the robot stands to work on them (world frame, m, rad).

- The *instrument row*: the procedure's objects lie in a row along the sterile table's near edge,
  each inside the reach of a station in front of it (the way a scrub nurse lays out a back table),
  at the same place relative to that station as in the per-skill grasp task
  (:data:`~roboassist_vla.envs.tasks.GRASP_SPAWN`, ``BIMANUAL_GRASP_SPAWN``), with the same jitter.
- A *work station*: the base pose from which a skill's expert works, the same relative to its object,
  place target or handover zone as the per-skill env's station (``station_reaching`` for a one-hand
  grasp, the docked table station for a two-hand one, ``PlaceEnv``'s and ``HandoverEnv``'s stations).
- The handover table's *slots* (the planner's ``handover_table/slot_k``): place target areas along
  the table, the middle one the per-skill place task's target area.
"""

from __future__ import annotations

import math

import mink
import numpy as np

from roboassist_vla.envs.tasks import (
    _BIMANUAL_JITTER,
    _GRASP_JITTER,
    BIMANUAL_CLEAR_RADIUS,
    BIMANUAL_GRASP_SPAWN,
    GRASP_SPAWN,
    PLACE_TARGET_CENTER,
    PLACE_TARGET_HALF,
    HandoverEnv,
)
from roboassist_vla.grasping.styles import GRASP_STYLES, GraspStyle, style_for
from roboassist_vla.safety.clearance import OrientedBox
from roboassist_vla.sim.scene.objects import object_class
from roboassist_vla.sim.scene.operating_room import Station, station_reaching, table_station
from roboassist_vla.sim.scene.randomization import SpawnRegion
from roboassist_vla.sim.scene.surgeon import Surgeon
from roboassist_vla.sim.scene.tables import STERILE_TABLE, TableConfig

GRASP_GAP_M = 0.2  # pelvis to table edge when grasping (the per-skill grasp task's station distance)
ROW_SPACING_M = 0.24  # between neighbouring one-hand objects' row positions along the edge
SLOT_SPACING_M = 0.26  # between the handover table's slots along its length
# navigate(operating_table) stops this far behind the handover station, facing the surgeon: the
# handover's own short step in is the part of the approach that is slowed most by L1.
HANDOVER_STAGING_M = 0.6


def row_positions(objects: tuple[str, ...]) -> dict[str, float]:
    """Each object's place along the sterile table's near edge (m from the edge's middle, table x):
    two-hand classes at the ends (they need room for both hands), one-hand classes between them."""
    two = [o for o in objects if object_class(o).hands == 2]
    one = [o for o in objects if object_class(o).hands != 2]
    along = {o: (k - (len(one) - 1) / 2.0) * ROW_SPACING_M for k, o in enumerate(one)}
    edge = (len(one) - 1) / 2.0 * ROW_SPACING_M + 0.36
    for k, o in enumerate(two):
        along[o] = edge if k % 2 else -edge
    return along


# Object classes whose first grasp lifts the object but does not hold it through a carry, and the grasp
# that does: the instrument's flat claw (the object's turns across the robot) loses it within ~0.5 s of
# the lift (0/6 still held 1.5 s later; easing, tilting and slower lifts tried: README), its lateral
# pinch holds. The lateral pinch needs the fingers along the object, which the right arm reaches only
# for turns within about -38..+51 deg of straight ahead; the station turns the base so that the object
# lies at such a turn. Turning right brings the body toward the table edge (the pelvis 0.13 m from it
# at -45 deg), hence the uneven range; 8 deg of margin for the station's heading tolerance and sway.
GRASP_TURN_RANGE = (math.radians(-30.0), math.radians(60.0))
GRASP_TURN_MARGIN = math.radians(8.0)


def _carrying_alternate(obj: str) -> GraspStyle:
    alternate = GRASP_STYLES[obj].alternate
    assert alternate is not None, f"{obj}'s grasp style names no alternate"
    return alternate


CARRY_GRASP: dict[str, GraspStyle] = {"surgical_instrument": _carrying_alternate("surgical_instrument")}


def grasp_heading(obj: str, object_yaw: float, facing: float) -> float:
    """The station heading (rad, world) for grasping ``obj`` lying at world yaw ``object_yaw`` from a
    station that faces the table at ``facing``: ``facing`` itself, or for a class of
    :data:`CARRY_GRASP` the smallest turn within :data:`GRASP_TURN_RANGE` (5 deg steps) at which the
    grasp expert chooses the carrying grasp (:func:`~roboassist_vla.grasping.styles.style_for`), also
    :data:`GRASP_TURN_MARGIN` either side; ``facing`` when no turn does."""
    want = CARRY_GRASP.get(obj)
    if want is None:
        return facing
    style = GRASP_STYLES[obj]

    def chosen(heading: float) -> GraspStyle:
        return style_for(style, mink.SE3.from_rotation(mink.SO3.from_z_radians(object_yaw - heading)))

    low, high = GRASP_TURN_RANGE
    for turn in sorted(np.arange(low, high + 1e-9, math.radians(5.0)), key=abs):
        heading = facing + float(turn)
        if all(chosen(heading + m) == want for m in (-GRASP_TURN_MARGIN, 0.0, GRASP_TURN_MARGIN)):
            return heading
    return facing


def grasp_station(
    table: TableConfig,
    obj: str,
    along: float,
    lies_at: np.ndarray | None = None,
    object_yaw: float | None = None,
) -> Station:
    """The station from which the robot grasps ``obj`` of the row position ``along`` on ``table`` (this
    episode's pose): where the per-skill grasp task's station stands relative to its spawn region.

    ``lies_at`` (world xy, m; one-hand classes): the station slides along the table edge to the object
    as it lies, keeping its distance from the edge. The walking base ends a station step up to 5 cm
    off, and added to the object's own ±4 cm spawn offset that put the object 5-10 cm aside of where
    the expert's grasp task ever had it (6 of 10 traced instrument grasps that missed, bench/deploy.py
    seeds 0-14); its depth offset stays, as in the grasp task. (Centring the station on the object
    instead, measured early on: the bottle knocked over, the instrument never lifted.) ``object_yaw``
    (world, rad): the station takes the heading of :func:`grasp_heading`, which may turn the base."""
    if object_class(obj).hands == 2:
        # Docked centred in front of it: the two-hand grasp has no reach to spare.
        nominal = table_station(table, GRASP_GAP_M, along)
        return Station(nominal.x, nominal.y, nominal.yaw)
    point = row_point(table, obj, along)
    if lies_at is not None:
        edge = np.array([math.cos(table.yaw), math.sin(table.yaw)])  # the row runs along table x
        point = point + edge * float(np.dot(np.asarray(lies_at, dtype=float)[:2] - point, edge))
    facing = table.yaw + math.pi / 2.0
    heading = facing if object_yaw is None else grasp_heading(obj, object_yaw, facing)
    return station_bringing(GRASP_SPAWN, point, heading)


def station_bringing(local_xy: tuple[float, float], target_xy: np.ndarray, yaw: float) -> Station:
    """The base pose of heading ``yaw`` that puts the robot-frame point ``local_xy`` (forward, left; m)
    over ``target_xy`` (world, m)."""
    c, s = math.cos(yaw), math.sin(yaw)
    x, y = local_xy
    return Station(float(target_xy[0] - (c * x - s * y)), float(target_xy[1] - (s * x + c * y)), yaw)


def row_point(table: TableConfig, obj: str, along: float) -> np.ndarray:
    """The nominal (x, y) of ``obj``'s row position: as far in front of its grasp station as the per-skill
    grasp task puts its target."""
    spot = BIMANUAL_GRASP_SPAWN if object_class(obj).hands == 2 else GRASP_SPAWN
    return np.asarray(table_station(table, GRASP_GAP_M, along).to_world(spot), dtype=float)


def instrument_row(table: TableConfig, objects: tuple[str, ...]) -> dict[str, SpawnRegion]:
    """Spawn regions of ``objects`` along the sterile ``table``'s near edge (see the module docstring)."""
    regions = {}
    for obj, along in row_positions(objects).items():
        centre = tuple(float(v) for v in row_point(table, obj, along))
        cls = object_class(obj)
        if cls.hands == 2:
            c, s = abs(math.cos(table.yaw)), abs(math.sin(table.yaw))
            fwd, left = _BIMANUAL_JITTER  # (toward the table, along it) of the robot facing it
            half = (c * left + s * fwd, s * left + c * fwd)
            regions[obj] = SpawnRegion(STERILE_TABLE, centre, half, squared_yaw=cls.squared_yaw,
                                       clear_radius=BIMANUAL_CLEAR_RADIUS[obj])  # fmt: skip
        else:
            regions[obj] = SpawnRegion(STERILE_TABLE, centre, _GRASP_JITTER)
    return regions


def slot_area(table: TableConfig, slot: int) -> OrientedBox:
    """The handover table's slot ``slot`` (0, 1, 2) as a target area (world frame)."""
    x, y = PLACE_TARGET_CENTER
    centre = table.to_world((x + (slot - 1) * SLOT_SPACING_M, y))
    return OrientedBox(centre, np.asarray(PLACE_TARGET_HALF), table.yaw)


# Half extents (along the table, across it; m) of an object's spot in the instrument row as a place
# target: inside half the row spacing, so that a returned object does not land on its neighbour's spot.
RETURN_HALF_M = (0.08, 0.08)


def return_area(table: TableConfig, obj: str, along: float) -> OrientedBox:
    """``obj``'s own spot in the instrument row on the sterile ``table`` (row position ``along``) as a
    place target area (world frame): where it is put back."""
    return OrientedBox(row_point(table, obj, along), np.asarray(RETURN_HALF_M), table.yaw)


def place_station(area: OrientedBox, table: TableConfig) -> Station:
    """The station from which the right hand places into ``area`` (the per-skill place task's)."""
    return station_reaching(np.asarray(area.center), table.yaw + math.pi / 2.0)


def handover_station(surgeon: Surgeon, back_m: float = 0.0) -> Station:
    """The station from which the right hand hands over into the surgeon's handover zone (the
    per-skill handover task's: facing the surgeon, the hand's reach point ``STANDOFF`` short of the
    zone centre), ``back_m`` (m) farther from the zone."""
    zone = surgeon.handover_zone()
    heading = np.array([math.cos(zone.yaw), math.sin(zone.yaw)])
    target = np.asarray(zone.center[:2]) + heading * (HandoverEnv.STANDOFF + back_m)
    return station_reaching(target, zone.yaw + math.pi)


def handover_staging(surgeon: Surgeon) -> Station:
    """Where ``navigate(operating_table)`` ends: :data:`HANDOVER_STAGING_M` behind the handover station."""
    st = handover_station(surgeon)
    back = HANDOVER_STAGING_M
    return Station(st.x - back * math.cos(st.yaw), st.y - back * math.sin(st.yaw), st.yaw)
