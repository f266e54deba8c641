"""The navigation skill of the operating room: walk to a named table's approach pose.

An approach pose faces a table from its -y (table-frame) long side, ``gap`` m from the edge (the
stations the per-skill tasks start from). At the operating table the pose is slid along the edge,
away from the surgeon, until it lies ``clearance`` m outside Ω_op: the robot works next to the
protected region, never in it. The path goes around every table top and around Ω_op (both grown
by the planner's clearance), then the closed-loop follower of :mod:`roboassist_vla.control.navigation`
aligns the pelvis; every command passes the whole-body controller's ``regulate`` hook (L1).
World frame, metres and radians.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping

import mujoco
import numpy as np

from roboassist_vla.control import (
    Footprint,
    NavigationConfig,
    NavigationResult,
    PathPlannerConfig,
    Pose2D,
    WholeBodyCommand,
    WholeBodyController,
    go_to,
    plan_path,
)
from roboassist_vla.envs.workflow import WALKING_STATION_GAP_M
from roboassist_vla.safety.clearance import Disc, ProtectedRegion
from roboassist_vla.sim.exceptions import ConfigError
from roboassist_vla.sim.scene.operating_room import table_station
from roboassist_vla.sim.scene.tables import OPERATING_TABLE, TableConfig

# Pelvis to table edge at an approach pose: closer, the standing G1's fingertips hit the table top.
APPROACH_GAP_M = WALKING_STATION_GAP_M
PATH_CLEARANCE_M = 0.3  # pelvis to any table top or Ω_op along the path
# Outside Ω_op at the operating table: L1's linear α is 1 from d_slow = 1 m on; closer, α scales the
# follower's small final corrections below what the policy steps for (measured: at 0.3-0.35 m the
# robot stalled 9 cm short in 20/20 runs). Closer work is the handover skill's, under L2.
OMEGA_CLEARANCE_M = 1.0
STAGING_M = PATH_CLEARANCE_M + 0.05  # where paths start and end: clear of the tables' grown tops


def approach_pose(
    tables: Mapping[str, TableConfig],
    table: str,
    region: ProtectedRegion | None = None,
    gap: float = APPROACH_GAP_M,
) -> Pose2D:
    """The approach pose of ``table`` (a key of ``tables``).

    Raises:
        ConfigError: unknown table, or no pose along the operating table's edge clears Ω_op.
    """
    if table not in tables:
        raise ConfigError("navigation.table", table, f"one of {sorted(tables)}")
    config = tables[table]
    if table != OPERATING_TABLE or region is None:
        station = table_station(config, gap)
        return Pose2D(station.x, station.y, station.yaw)
    half = config.length / 2.0
    discs = [s for s in region.shapes if isinstance(s, Disc)]
    # Nearest the middle of the edge first, then further back: Ω_op grows the table by a margin.
    candidates = [
        (g, a) for g in np.arange(gap, gap + 1.51, 0.05) for a in sorted(np.linspace(-half, half, 9), key=abs)
    ]
    for offset, along in candidates:
        station = table_station(config, float(offset), float(along))
        xy = np.array([station.x, station.y])
        clear_of_surgeon = all(
            np.linalg.norm(xy - np.asarray(d.center)) > d.radius + STAGING_M for d in discs
        )
        if clear_of_surgeon and region.clearance(xy) >= OMEGA_CLEARANCE_M:
            return Pose2D(station.x, station.y, station.yaw)
    raise ConfigError("navigation.table", table, f"an edge with a pose {OMEGA_CLEARANCE_M} m outside Ω_op")


def room_footprints(tables: Mapping[str, TableConfig], region: ProtectedRegion | None) -> list[Footprint]:
    """What the path must go around: every table top and Ω_op's discs (the surgeon). Ω_op's box part is
    the operating table grown by a margin: the table's own footprint keeps the path off it, and L1
    slows any approach to it."""
    footprints = [
        Footprint.rectangle(*t.center, t.length / 2.0, t.width / 2.0, t.yaw) for t in tables.values()
    ]
    for shape in region.shapes if region is not None else ():
        if isinstance(shape, Disc):
            footprints.append(Footprint.disc(float(shape.center[0]), float(shape.center[1]), shape.radius))
    return footprints


def walk_to_table(
    controller: WholeBodyController,
    data: mujoco.MjData,
    tables: Mapping[str, TableConfig],
    table: str,
    region: ProtectedRegion | None = None,
    cfg: NavigationConfig | None = None,
    timeout: float = 40.0,
    upper_body: WholeBodyCommand | None = None,
    gap: float = APPROACH_GAP_M,
    on_tick: Callable[[], None] | None = None,
) -> tuple[Pose2D, NavigationResult]:
    """Walk the robot of ``controller`` to ``table``'s approach pose; returns the goal and the result.
    ``gap``: pelvis to table edge at the pose, m; ``on_tick``: see :func:`~roboassist_vla.control.go_to`.

    Raises:
        NavigationFailed: no clear path (from the planner).
        RobotFell: the robot fell on the way.
    """
    here = controller.base_state(data)
    goal, waypoints = table_route(Pose2D(here.x, here.y, here.yaw), tables, table, region, gap)
    return goal, go_to(controller, data, goal, waypoints, cfg, timeout, upper_body, on_tick=on_tick)


def table_route(
    here: Pose2D,
    tables: Mapping[str, TableConfig],
    table: str,
    region: ProtectedRegion | None = None,
    gap: float = APPROACH_GAP_M,
) -> tuple[Pose2D, list[tuple[float, float]]]:
    """``table``'s approach pose and the waypoints from ``here`` to it (around the tables and Ω_op).

    Raises:
        NavigationFailed: no clear path (from the planner).
    """
    return route_to(here, approach_pose(tables, table, region, gap), tables, region)


def route_to(
    here: Pose2D, goal: Pose2D, tables: Mapping[str, TableConfig], region: ProtectedRegion | None = None
) -> tuple[Pose2D, list[tuple[float, float]]]:
    """``goal`` and the waypoints from ``here`` to it: back off to a staging point clear of the table
    tops, around them and Ω_op, to the goal's staging point."""
    start = _staging_point(here, tables)
    end = _staging_point(goal, tables)
    path = plan_path(
        start, end, room_footprints(tables, region), PathPlannerConfig(clearance=PATH_CLEARANCE_M)
    )
    return goal, [p for p in (start, *path, end) if math.dist(p, (here.x, here.y)) > 0.05]


def _staging_point(pose: Pose2D, tables: Mapping[str, TableConfig]) -> tuple[float, float]:
    """``pose`` moved straight back (against its heading) until it is ``STAGING_M`` from every table
    top: a station is closer to its table than the path's clearance, so paths start and end here."""
    back = np.array([-math.cos(pose.yaw), -math.sin(pose.yaw)])
    xy = np.array([pose.x, pose.y])
    for _ in range(40):
        if min(t.footprint().signed_distance(xy) for t in tables.values()) >= STAGING_M:
            break
        xy = xy + 0.025 * back
    return float(xy[0]), float(xy[1])
