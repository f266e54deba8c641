"""``--perception=camera``: s_t with the object sites from the camera table inventory and memory M_t.

Same interface as :class:`~roboassist_vla.runtime.privileged_perception.PrivilegedPerception`
(``robot_location``, ``held_by``, ``world(objects) -> WorldState``); the channels:

- ``object_at(o, s)`` **from the cameras**: each inventory update renders the configured cameras
  (global and head, RGB-D), finds the objects on the sterile and handover table tops and classifies
  them among the procedure's objects (the items prepared for it are known)
  (:class:`~roboassist_vla.perception.table_inventory.inventory.TableInventory`; no object pose is
  read from MuJoCo) and feeds :class:`~roboassist_vla.perception.table_inventory.memory.ObjectMemory`,
  which keeps every object's last seen place while it is out of view;
- ``holding(h, o)`` **proprioceptive/privileged**: the hand-contact and lift check of
  ``PrivilegedPerception.held_by`` (a real robot reads its hand's tactile and joint torques); a
  grasp makes the memory mark the object held, a release puts it on the table/slot under the palm
  that held it (the palm's pose from forward kinematics) until a camera sees it elsewhere;
- ``robot_at(l)`` **privileged** (the base pose, as localisation would give it);
- ``delivered(o)`` **privileged**: the env's delivery predicate (the surgeon's hand took it).

The room's map (table tops, their heights and the handover slots) and the cameras' poses are robot
and room knowledge, read from the model. An inventory update runs at most every
``update_period_s`` of simulated time, and whenever the set of held objects changed (a grasp or
release is seen at once); between updates the last state is reused.

For scoring only, every ``world`` call also counts how its object sites agree with the privileged
reading (:attr:`CameraPerception.agreement`); nothing decides on it.
"""

from __future__ import annotations

import math
import time
import weakref
from collections import Counter

import numpy as np

from roboassist_vla.control import Pose2D
from roboassist_vla.envs.workflow import WorkflowEnv
from roboassist_vla.perception.table_inventory.camera_model import clearly_in_view
from roboassist_vla.perception.table_inventory.classifier import ObjectClassifier
from roboassist_vla.perception.table_inventory.config import InventoryConfig
from roboassist_vla.perception.table_inventory.inventory import Detection, TableInventory
from roboassist_vla.perception.table_inventory.memory import Availability, ObjectMemory
from roboassist_vla.perception.table_inventory.rgbd import RgbdFrame, RgbdRenderer, camera_id
from roboassist_vla.perception.table_inventory.self_filter import RobotSelfFilter
from roboassist_vla.perception.table_inventory.table_map import SlotArea, TableTop, table_at
from roboassist_vla.planner.vocabulary import HANDOVER_SLOTS, HANDOVER_TABLE, STERILE_TABLE
from roboassist_vla.planner.world_state import WorldState
from roboassist_vla.runtime.privileged_perception import PrivilegedPerception
from roboassist_vla.runtime.work_stations import slot_area
from roboassist_vla.sim.rendering import RenderConfig
from roboassist_vla.sim.scene.objects import object_class

UPDATE_PERIOD_S = 1.0
RELEASE_BELOW_M = 0.35  # a palm at most this far above a top lets go onto that top


def table_map(env: WorkflowEnv) -> tuple[TableTop, ...]:
    """The sterile and handover table tops of ``env``'s episode (the room's map) with the handover slots."""
    assert env.sample is not None
    m, d = env.model, env.data
    out = []
    for name in (STERILE_TABLE, HANDOVER_TABLE):
        cfg = env.sample.tables[name]
        gid = m.geom(env.scene.tables[name].top_geom).id
        top = float(d.geom_xpos[gid][2] + m.geom_size[gid][2])
        slots: tuple[SlotArea, ...] = ()
        if name == HANDOVER_TABLE:
            areas = [slot_area(cfg, k) for k in range(len(HANDOVER_SLOTS))]
            slots = tuple(
                SlotArea(
                    s,
                    (float(a.center[0]), float(a.center[1])),
                    (float(a.half_extents[0]), float(a.half_extents[1])),
                )
                for s, a in zip(HANDOVER_SLOTS, areas, strict=True)
            )
        out.append(TableTop(name, tuple(float(v) for v in cfg.center), float(cfg.yaw),
                            (cfg.length / 2.0, cfg.width / 2.0), top, slots))  # fmt: skip
    return tuple(out)


class CameraPerception:
    """s_t of ``env`` with object sites from the cameras (see the module docstring); ``standby``: the
    standby pose. An unknown camera in ``cfg.cameras`` is a one-line ``InventoryConfigError``."""

    name = "camera"

    def __init__(
        self, env: WorkflowEnv, standby: Pose2D, cfg: InventoryConfig | None = None,
        update_period_s: float = UPDATE_PERIOD_S,
    ) -> None:  # fmt: skip
        self.env = env
        self.cfg = cfg or InventoryConfig()
        for camera in self.cfg.cameras:
            camera_id(env.model, camera)
        self.update_period_s = update_period_s
        self.privileged = PrivilegedPerception(env, standby)
        self.classifier = ObjectClassifier.load(self.cfg.model)
        self.self_filter = RobotSelfFilter(env.model)
        self.memory = ObjectMemory()
        self.renderer = RgbdRenderer(env.model, RenderConfig(self.cfg.width, self.cfg.height))
        weakref.finalize(self, self.renderer.close)  # a GL context left to exit prints errors
        self._inventory: TableInventory | None = None
        self._held: dict[str, str] = {}  # object -> hand, at the last update
        self._last_update = -math.inf
        self._last_time = math.nan
        self.frames: list[RgbdFrame] = []
        self.detections: list[Detection] = []
        self.update_ms: list[float] = []
        # Per world() call and object: same site as the privileged reading, a different site, a site
        # only the camera has (privileged: none yet, e.g. still settling), or only privileged has.
        self.agreement: Counter[str] = Counter()

    # ------------------------------------------------------------------- the privileged channels
    def robot_location(self) -> str | None:
        return self.privileged.robot_location()

    def held_by(self, obj: str) -> str | None:
        return self.privileged.held_by(obj)

    # ------------------------------------------------------------------------------ the inventory
    @property
    def inventory(self) -> TableInventory:
        """The inventory over this episode's table map (built at the first update: the map is drawn
        at reset)."""
        if self._inventory is None:
            self._inventory = TableInventory(self.classifier, table_map(self.env), self.cfg.min_confidence)
        return self._inventory

    def _palm(self, hand: str, obj: str) -> np.ndarray:
        d, m = self.env.data, self.env.model
        sides = ("left", "right") if object_class(obj).hands == 2 else (hand,)
        return np.mean([d.xpos[m.body(f"{s}_hand_palm").id] for s in sides], axis=0)

    def _released(self, obj: str, hand: str, now: float) -> None:
        palm = self._palm(hand, obj)
        table = table_at(tuple(self.inventory.tables.values()), palm, tolerance_m=0.05)
        if table is None or palm[2] - table.top_z > RELEASE_BELOW_M:
            self.memory.released(obj, now, None, None)
            return
        position = np.array([palm[0], palm[1], table.top_z + object_class(obj).rest_height])
        self.memory.released(obj, now, table.slot_of(palm[:2]) or table.name, position)

    def observe(self, objects: tuple[str, ...] | None = None) -> list[Detection]:
        """Render the cameras, detect, and update the memory now (the timed inventory update);
        ``objects``: the objects known to be in the room (with ``cfg.known_objects_only``)."""
        start = time.perf_counter()
        data = self.env.data
        self.frames = [self.renderer.frame(data, c) for c in self.cfg.cameras]
        expected = objects if self.cfg.known_objects_only else None
        detections = self.inventory.detect(
            self.frames, lambda p: self.self_filter.robot_mask(data, p), expected
        )
        self.detections = [d for d in detections if d.object_class not in self._held]
        self.memory.observe(self.env.time, self.detections, lambda p: clearly_in_view(self.frames, p))
        self._last_update = self.env.time
        self.update_ms.append(1e3 * (time.perf_counter() - start))
        return self.detections

    def update(self, objects: tuple[str, ...]) -> None:
        """Bring M_t up to now for ``objects``: deliveries, grasps and releases, then (when due) one
        inventory update."""
        env, now = self.env, self.env.time
        delivered = {d.object for d in env.deliveries if d.mode == "handover"}
        for obj in delivered:
            if self.memory.availability(obj) is not Availability.DELIVERED:
                self.memory.delivered(obj, now)
        held = {}
        for obj in objects:
            hand = None if obj in delivered else self.held_by(obj)
            if hand is not None:
                held[obj] = hand
                if self.memory.availability(obj) is not Availability.HELD:
                    self.memory.grasped(obj, now)
        for obj, hand in self._held.items():
            if obj not in held and obj not in delivered:
                self._released(obj, hand, now)
        changed = held != self._held
        self._held = held
        if changed or now - self._last_update >= self.update_period_s - 1e-9:
            self.observe(objects)

    def world(self, objects: tuple[str, ...]) -> WorldState:
        """s_t over ``objects`` (the procedure's); sites from M_t."""
        if self.env.time != self._last_time:
            self.update(objects)
            self._last_time = self.env.time
        delivered = {d.object for d in self.env.deliveries if d.mode == "handover"}
        hands: dict[str, str] = {}
        for obj, hand in self._held.items():
            if obj in objects and hand not in hands:
                hands[hand] = obj
        sites: dict[str, str] = {}
        for obj in objects:
            site = self.memory.site_of(obj)
            if obj in delivered or obj in hands.values() or site is None:
                continue
            if not (site in HANDOVER_SLOTS and site in sites.values()):
                sites[obj] = site
        self._score(objects, sites)
        return WorldState.from_layout(self.robot_location(), sites, hands, delivered)

    def _score(self, objects: tuple[str, ...], sites: dict[str, str]) -> None:
        reference = self.privileged.world(objects).object_sites()
        for obj in objects:
            mine, truth = sites.get(obj), reference.get(obj)
            if mine is None and truth is None:
                continue
            if mine == truth:
                self.agreement["same"] += 1
            elif mine is None or truth is None:
                self.agreement["camera_only" if truth is None else "privileged_only"] += 1
            else:
                self.agreement["different"] += 1

    def close(self) -> None:
        self.renderer.close()
