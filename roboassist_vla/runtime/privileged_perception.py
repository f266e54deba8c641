"""The symbolic world state s_t derived from the simulation's own state (privileged perception).

Read from MuJoCo, not from camera frames (the report lists this channel as privileged):

- ``robot_at(l)``: the pelvis within :data:`AT_TABLE_M` of a table top (any point of its footprint)
  and facing it within :data:`FACING_RAD`; at the operating table: within :data:`AT_POSE_M` of the
  handover staging pose or station; ``standby``: within :data:`AT_POSE_M` of the standby pose;
- ``holding(h, o)``: the object touches hand ``h`` (both hands for a two-hand class, reported as
  held by the right) and nothing but the robot (a carried object may lean on the forearm), and is
  lifted :data:`HELD_LIFT_M` above the tables objects rest on (sterile, handover);
- ``object_at(o, s)``: at rest on the sterile table top, or on the handover table in the slot whose
  area's centre is nearest;
- ``delivered(o)``: the env's delivery predicate counted a handover of ``o``.

Frames are world; lengths m, angles rad.
"""

from __future__ import annotations

import math

import numpy as np

from roboassist_vla.control import Pose2D
from roboassist_vla.envs.workflow import WorkflowEnv
from roboassist_vla.planner.vocabulary import (
    HANDOVER_SLOTS,
    HANDOVER_TABLE,
    OPERATING_TABLE,
    STANDBY,
    STERILE_TABLE,
)
from roboassist_vla.planner.world_state import WorldState
from roboassist_vla.runtime.work_stations import handover_staging, handover_station, slot_area
from roboassist_vla.sim.scene.contacts import contact_partners
from roboassist_vla.sim.scene.objects import object_class

AT_TABLE_M = 0.6  # pelvis to the table top's footprint
FACING_RAD = math.radians(50.0)
AT_POSE_M = 0.35  # pelvis to a named pose
HELD_LIFT_M = 0.03  # above the height where it rested on a table
ON_TOP_M = 0.03  # an object's lowest point within this of a table top counts as resting on it


class PrivilegedPerception:
    """Reads s_t from ``env`` (see the module docstring); ``standby``: the standby pose."""

    name = "privileged"

    def __init__(self, env: WorkflowEnv, standby: Pose2D) -> None:
        self.env = env
        self.standby = standby
        m = env.model
        self._tops = {name: m.geom(t.top_geom).id for name, t in env.scene.tables.items()}
        root = m.body_rootid[m.body("pelvis").id]
        self._robot_geoms = np.flatnonzero(m.body_rootid[m.geom_bodyid] == root)

    def robot_location(self) -> str | None:
        env = self.env
        x, y, yaw = (float(v) for v in env.base_pose())
        if math.hypot(x - self.standby.x, y - self.standby.y) < AT_POSE_M:
            return STANDBY
        for pose in (handover_staging(env.surgeon), handover_station(env.surgeon)):
            if math.hypot(x - pose.x, y - pose.y) < AT_POSE_M:
                return OPERATING_TABLE
        assert env.sample is not None
        for name in (STERILE_TABLE, HANDOVER_TABLE):
            table = env.sample.tables[name]
            if table.footprint().signed_distance(np.array([x, y])) > AT_TABLE_M:
                continue
            centre = np.asarray(table.center)
            bearing = math.atan2(centre[1] - y, centre[0] - x)
            if abs(math.remainder(bearing - yaw, 2 * math.pi)) < FACING_RAD:
                return name
        return None

    def _top_height(self, table: str) -> float:
        gid = self._tops[table]
        return float(self.env.data.geom_xpos[gid][2] + self.env.model.geom_size[gid][2])

    def held_by(self, obj: str) -> str | None:
        """The hand holding ``obj`` (``"right"`` for a two-hand hold), or None."""
        env = self.env
        body, geoms = env.object_ids(obj)
        partners = contact_partners(env.data, geoms)
        if partners.size == 0:
            return None
        hands = np.concatenate([env.hand_geoms("left"), env.hand_geoms("right")])
        if not np.isin(partners, self._robot_geoms).all():
            return None  # resting on something besides the robot
        if not np.isin(partners, hands).any():
            return None  # lying on the arm, not in a hand
        cls = object_class(obj)
        bottom = float(env.data.xpos[body][2]) - cls.rest_height
        if bottom - min(self._top_height(t) for t in (STERILE_TABLE, HANDOVER_TABLE)) < HELD_LIFT_M:
            return None
        on = {s: bool(np.isin(partners, env.hand_geoms(s)).any()) for s in ("left", "right")}
        if cls.hands == 2:
            return "right" if on["left"] and on["right"] else None
        return "right" if on["right"] else "left"

    def site_of(self, obj: str) -> str | None:
        env = self.env
        body, geoms = env.object_ids(obj)
        partners = contact_partners(env.data, geoms)
        for table in (STERILE_TABLE, HANDOVER_TABLE):
            if self._tops[table] not in partners:
                continue
            if np.isin(partners, np.concatenate([env.hand_geoms("left"), env.hand_geoms("right")])).any():
                return None  # still in a hand
            if table == STERILE_TABLE:
                return STERILE_TABLE
            assert env.sample is not None
            xy = env.data.xpos[body][:2]
            areas = [slot_area(env.sample.tables[HANDOVER_TABLE], k) for k in range(len(HANDOVER_SLOTS))]
            return HANDOVER_SLOTS[int(np.argmin([np.linalg.norm(xy - a.center) for a in areas]))]
        return None

    def world(self, objects: tuple[str, ...]) -> WorldState:
        """s_t over ``objects`` (the procedure's; the other classes are not tracked)."""
        delivered = {d.object for d in self.env.deliveries if d.mode == "handover"}
        held: dict[str, str] = {}
        sites: dict[str, str] = {}
        for obj in objects:
            if obj in delivered:
                continue
            hand = self.held_by(obj)
            if hand is not None and hand not in held:
                held[hand] = obj
                continue
            site = self.site_of(obj)
            if site is not None and not (site in HANDOVER_SLOTS and site in sites.values()):
                sites[obj] = site
        return WorldState.from_layout(self.robot_location(), sites, held, delivered)
