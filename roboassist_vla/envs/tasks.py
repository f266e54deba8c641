"""The per-skill tasks (grasp, place, handover) and the whole-workflow environment.

Every task starts the robot at a fixed-base station (pelvis held, see
:mod:`roboassist_vla.sim.scene.operating_room`) and owns its success predicate
(:mod:`roboassist_vla.envs.predicates`):

- ``GraspEnv`` (``grasp_<class>``): the robot stands at the sterile table; the target object lies
  within the right hand's reach (seeded ±4 cm and yaw), the other classes as distractors elsewhere on
  the table, none within a hand's width of it (the sampler redraws such scenes,
  :mod:`roboassist_vla.sim.scene.scene_validity`). Success: the object is >= 5 cm above its resting
  height and touches the hand only. A two-hand class (``ObjectClass.hands == 2``: the aluminium box,
  the surgical drape) drives both arms, lies centred between the hands, squared with the table, and
  may touch both hands.
- ``PlaceEnv`` (``place``): the robot stands at the handover table holding the object, in the closed
  grasp the grasp skill ends in or, for the flat classes, on the open palm (established by physics,
  :mod:`roboassist_vla.envs.in_hand`). Success: the object rests inside the target area on
  the handover table and no hand touches it.
- ``HandoverEnv`` (``handover``): the robot stands outside Ω_op facing the surgeon, holding the
  object; the surgeon turns and holds the right hand out palm-up in the handover zone. Success: the
  object lies on the surgeon's hand inside the zone, the robot's hand has let go, and no robot body
  has entered Ω_op outside the handover corridor during the episode. A two-hand class is carried in
  both hands and received in both of the surgeon's hands, side by side; it also needs the robot's
  palms retracted from it.

The whole-workflow environment is :mod:`roboassist_vla.envs.workflow`.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from roboassist_vla.envs.base import RoboAssistEnv
from roboassist_vla.envs.in_hand import HeldStart, InHandStart, check_in_hand_class
from roboassist_vla.envs.layout import ArmSelection
from roboassist_vla.envs.predicates import (
    GraspCheck,
    HandoverCheck,
    PlaceCheck,
    TwoHandHandoverCheck,
    grasp_check,
    handover_check,
    omega_violation,
    place_check,
    two_hand_handover_check,
)
from roboassist_vla.envs.registration import task_arms
from roboassist_vla.envs.two_hand_start import TWO_HAND_CARRY_POINT, TwoHandHeldStart, TwoHandStart
from roboassist_vla.sim.exceptions import ConfigError
from roboassist_vla.sim.scene import objects as scene_objects
from roboassist_vla.sim.scene.objects import OBJECT_CLASS_NAMES, bounding_half_extents
from roboassist_vla.sim.scene.operating_room import (
    RIGHT_HAND_REACH,
    Station,
    station_reaching,
    table_station,
)
from roboassist_vla.sim.scene.randomization import EpisodeSample, SpawnRegion
from roboassist_vla.sim.scene.regions import OrientedBox
from roboassist_vla.sim.scene.surgeon import SurgeonScript, handover_script
from roboassist_vla.sim.scene.tables import HANDOVER_TABLE, STERILE_TABLE, TableConfig

# The handover table's target area, in the table's frame: centre (m) and half extents (m).
PLACE_TARGET_CENTER = (0.0, -0.1)
PLACE_TARGET_HALF = (0.12, 0.1)
_GRASP_JITTER = (0.04, 0.04)
# Where the grasp target spawns, (forward, left) of the pelvis at the station, m: 5 cm closer than the
# hand's nominal reach point, because every grasp pose of the ±4 cm region around that point lay
# 3-7 cm outside the right arm's workspace (measured by the grasp expert's IK); from here all are
# reachable within 1.2 mm.
GRASP_SPAWN = (0.31, -0.12)
# The same for a two-hand class: centred between the hands, (forward, left) of the pelvis, m. The box's
# near face must stay 3 cm inside the table edge (0.20 m ahead): its 9.3 cm half depth (11 cm turned by
# its 0.1 rad squared_yaw) puts its centre >= 0.34 m ahead. The arms have little reach beyond: an IK
# scan of BimanualGraspExpert's palm path (palms up under the handles, then up) stopped 1-5 cm short
# for centres 0.375-0.38 m ahead with the box 4 cm aside and turned 0.13 rad, and in the benchmark
# (bench/experts.py) the palms that fell short of their under-handle spots let the box drop. So for a
# two-hand class the robot docks at the table as it lies (the station follows the table's ±3 cm
# jitter, ``_station``) and the box lies 0.34-0.36 m ahead, ±3 cm aside.
BIMANUAL_GRASP_SPAWN = (0.35, 0.0)
_BIMANUAL_JITTER = (0.01, 0.03)
# Distractors keep this far (m, disc) from a two-hand target's centre, by class. The box: the palms
# work up to ~0.26 m out along the handles' axis (pre-grasp, thumbs); with only the box's 0.19 m
# footprint disc kept clear, a bottle beside a handle stopped the descending hand (seed 7 of the first
# design). The drape: the palms' backs stand 0.19 m out at the pre-grasp (palms facing the 0.125 m end
# faces, 3 cm out); 0.28 m leaves no room for the box as a distractor on the table.
BIMANUAL_CLEAR_RADIUS: dict[str, float] = {"aluminum_box": 0.28, "surgical_drape": 0.22}


def grasp_arms(object_class: str) -> ArmSelection:
    """The arms :class:`GraspEnv` drives for ``object_class`` by default: both for a two-hand class."""
    scene_objects.object_class(object_class, "env.object_class")
    return task_arms(f"grasp_{object_class}")  # type: ignore[return-value]


def place_arms(object_class: str) -> ArmSelection:
    """The arms :class:`PlaceEnv` (and :class:`HandoverEnv`) drives for ``object_class`` by default: both
    for a two-hand class (the ``place`` and ``handover`` task ids name no object, so the arms follow the
    class)."""
    return "both" if scene_objects.object_class(object_class, "env.object_class").hands == 2 else "right"


def _reach(side: str) -> tuple[float, float]:
    x, y = RIGHT_HAND_REACH
    return (x, y if side == "right" else -y)


def _station_over(target_xy: np.ndarray, yaw: float, side: str) -> Station:
    """The base pose of heading ``yaw`` that brings ``side``'s reach point over ``target_xy``."""
    if side == "right":
        return station_reaching(target_xy, yaw)
    return _station_bringing(_reach(side), target_xy, yaw)


def _station_bringing(local_xy: tuple[float, float], target_xy: np.ndarray, yaw: float) -> Station:
    """The base pose of heading ``yaw`` that brings the robot-frame point ``local_xy`` (forward, left;
    m) over ``target_xy`` (world, m)."""
    c, s = math.cos(yaw), math.sin(yaw)
    x, y = local_xy
    return Station(float(target_xy[0] - (c * x - s * y)), float(target_xy[1] - (s * x + c * y)), yaw)


class GraspEnv(RoboAssistEnv):
    """Grasp one object of ``object_class`` from the sterile table and lift it.

    Args:
        object_class: the target's class name.
        distractors: also spawn the other six classes on the sterile table.
        arms: the arms the action drives; ``None``: :func:`grasp_arms` (``"both"`` for a two-hand
            class, which accepts nothing else; ``"right"`` otherwise).
        **kwargs: see :class:`RoboAssistEnv`.
    """

    task = "grasp"

    def __init__(
        self,
        object_class: str = "bottle",
        distractors: bool = True,
        arms: ArmSelection | None = None,
        **kwargs: Any,
    ) -> None:
        cls = scene_objects.object_class(object_class, "env.object_class")
        if arms is None:
            arms = grasp_arms(object_class)
        if cls.hands == 2 and arms != "both":
            raise ConfigError("env.arms", arms, f"'both': the {object_class} is grasped with two hands")
        self.target = object_class
        self.two_hand = cls.hands == 2
        self.distractors = distractors
        super().__init__(arms=arms, **kwargs)
        self.task = f"grasp_{object_class}"
        # The hand geoms the target may touch: the primary hand's; both hands' for a two-hand class.
        sides = self.layout.sides if self.two_hand else (self.layout.primary_side,)
        self._grasping_geoms = np.concatenate([self.hand_geoms(side) for side in sides])
        self.task_description = f"Pick up the {object_class.replace('_', ' ')} from the sterile table."

    def _nominal_station(self) -> Station:
        return table_station(self.scene.tables[STERILE_TABLE].config, self.scene.config.station_distance)

    def _spawn_regions(self) -> dict[str, SpawnRegion]:
        if self.two_hand:
            station = self._nominal_station()
            centre = station.to_world(BIMANUAL_GRASP_SPAWN)
            squared = scene_objects.object_class(self.target).squared_yaw
            # The region's half extents are world-aligned: the station's (forward, left) jitter, turned.
            c, s = abs(math.cos(station.yaw)), abs(math.sin(station.yaw))
            fwd, left = _BIMANUAL_JITTER
            half = (c * fwd + s * left, s * fwd + c * left)
            region = SpawnRegion(STERILE_TABLE, tuple(centre), half, squared_yaw=squared,
                                 clear_radius=BIMANUAL_CLEAR_RADIUS[self.target])  # fmt: skip
        else:
            x, y = GRASP_SPAWN
            side = self.layout.primary_side
            reach = self._nominal_station().to_world((x, y if side == "right" else -y))
            region = SpawnRegion(STERILE_TABLE, tuple(reach), _GRASP_JITTER)
        return {self.target: region}

    def _sample(self, rng: np.random.Generator) -> EpisodeSample:
        on_table = self.scene.config.objects if self.distractors else (self.target,)
        return self.scene.sample(rng, on_table=on_table, regions=self._spawn_regions())

    def _station(self, sample: EpisodeSample) -> Station:
        if self.two_hand:  # docked at the table as it lies: the two-hand grasp has no reach to spare
            return table_station(sample.tables[STERILE_TABLE], self.scene.config.station_distance)
        return self._nominal_station()

    def _check(self) -> GraspCheck:
        body, geoms = self.object_ids(self.target)
        assert self.sample is not None
        rest_z = self.sample.objects[self.target].pos[2] - 0.001
        return grasp_check(self.data, body, geoms, self._grasping_geoms, rest_z)


class _HeldObjectEnv(RoboAssistEnv):
    """Tasks that start with ``object_class`` held in the primary hand or, for a two-hand class of a
    task that allows one (:attr:`TWO_HAND`), in both hands (:mod:`roboassist_vla.envs.two_hand_start`;
    the action then drives both arms)."""

    TWO_HAND = False  # whether the task takes a two-hand class

    def __init__(self, object_class: str = "gauze", arms: ArmSelection | None = None, **kwargs: Any) -> None:
        cls = scene_objects.object_class(object_class, "env.object_class")
        self.two_hand = self.TWO_HAND and cls.hands == 2
        if self.two_hand:
            if arms not in (None, "both"):
                raise ConfigError("env.arms", arms, f"'both': the {object_class} is carried with two hands")
            arms = "both"
        else:
            check_in_hand_class(object_class, "env.object_class")
        self.held = object_class
        super().__init__(arms=arms or "right", **kwargs)
        self._in_hand: InHandStart | TwoHandStart
        if self.two_hand:
            top = self.model.geom(self.scene.tables[HANDOVER_TABLE].top_geom).id
            self._in_hand = TwoHandStart(self, object_class, top)
        else:
            self._in_hand = InHandStart(self, object_class, self.layout.primary_side)
        self.held_start: HeldStart | TwoHandHeldStart | None = None

    def holding_geoms(self) -> np.ndarray:
        """The hand geoms that hold the object: the primary hand's, both hands' for a two-hand class."""
        sides = self.layout.sides if self.two_hand else (self.layout.primary_side,)
        return np.concatenate([self.hand_geoms(side) for side in sides])

    def _sample(self, rng: np.random.Generator) -> EpisodeSample:
        others = tuple(n for n in self.scene.config.objects if n != self.held)
        return self.scene.sample(rng, on_table=others)

    def _after_reset(self, sample: EpisodeSample) -> None:
        # Drawn after the scene sample from the same seeded stream: same seed => same start.
        self.held_start = self._in_hand.apply(self.np_random)


def place_target(table: TableConfig) -> OrientedBox:
    """The handover table's target area on the floor plane (world frame)."""
    return OrientedBox(table.to_world(PLACE_TARGET_CENTER), np.asarray(PLACE_TARGET_HALF), table.yaw)


class PlaceEnv(_HeldObjectEnv):
    """Put the held object down inside the handover table's target area and let go (a two-hand class:
    carried in both hands, the action drives both arms; ``arms`` is then ``"both"`` or ``None``)."""

    task = "place"
    TWO_HAND = True

    def __init__(self, object_class: str = "gauze", **kwargs: Any) -> None:
        super().__init__(object_class, **kwargs)
        self.task_description = (
            f"Place the {object_class.replace('_', ' ')} in the handover table's target area."
        )

    def _station(self, sample: EpisodeSample) -> Station:
        nominal = self.scene.tables[HANDOVER_TABLE].config
        target = nominal.to_world(PLACE_TARGET_CENTER)
        yaw = nominal.yaw + math.pi / 2.0
        if self.two_hand:  # the carry point between the hands over the target centre
            return _station_bringing(TWO_HAND_CARRY_POINT, target, yaw)
        return _station_over(target, yaw, self.layout.primary_side)

    def target_area(self) -> OrientedBox:
        assert self.sample is not None
        return place_target(self.sample.tables[HANDOVER_TABLE])

    def _check(self) -> PlaceCheck:
        body, geoms = self.object_ids(self.held)
        top = self.model.geom(self.scene.tables[HANDOVER_TABLE].top_geom).id
        hands = self.holding_geoms()
        return place_check(self.model, self.data, body, geoms, hands, top, self.target_area())


class HandoverEnv(_HeldObjectEnv):
    """Deliver the held object into the surgeon's extended hand without entering Ω_op beyond the
    handover corridor. A two-hand class is carried in both hands (the action drives both arms; ``arms``
    is then ``"both"`` or ``None``) and received in both of the surgeon's hands, held out side by side
    (:func:`~roboassist_vla.sim.scene.surgeon.receiving_pose`); it is delivered once it lies on both
    and the robot's hands have let go and retracted (:func:`two_hand_handover_check`)."""

    task = "handover"
    TWO_HAND = True
    # The robot's reach point stops this far short of the zone centre (m), on the robot's side.
    STANDOFF = 0.08
    # The zone centre lies this far (m) beyond the two-hand carry point (TWO_HAND_CARRY_POINT, 0.35 m
    # ahead of the pelvis): the object, raised to the surgeon's palms (~0.35 m above the pelvis), is then
    # within the arms' reach over them (IK: the box up to ~0.43 m ahead at that height, the drape
    # ~0.42 m) and, pulled back 0.17 m to rise in front of their fingertips, clear of the robot's chest.
    TWO_HAND_STANDOFF = 0.07

    def __init__(self, object_class: str = "gauze", **kwargs: Any) -> None:
        super().__init__(object_class, **kwargs)
        self.task_description = f"Hand the {object_class.replace('_', ' ')} to the surgeon."
        self.receiving_hands = 2 if self.two_hand else 1
        self._violated = False
        self._held_steps = 0
        if self.two_hand:
            m, hands = self.model, self._in_hand.hands.hands
            self._palm_sites = np.array([m.site(hands[s].palm_site).id for s in self.layout.sides])
            self._held_half = bounding_half_extents(scene_objects.object_class(object_class))

    def _surgeon_script(self, sample: EpisodeSample, rng: np.random.Generator) -> SurgeonScript:
        return handover_script(
            self.scene.config.surgeon.handover_turn, start=0.0, base=sample.surgeon_working,
            hands=self.receiving_hands,
        )  # fmt: skip

    def _station(self, sample: EpisodeSample) -> Station:
        zone = self.surgeon.handover_zone(self.receiving_hands)
        heading = np.array([math.cos(zone.yaw), math.sin(zone.yaw)])
        yaw = zone.yaw + math.pi
        if self.two_hand:
            target = np.asarray(zone.center[:2]) + heading * self.TWO_HAND_STANDOFF
            return _station_bringing(TWO_HAND_CARRY_POINT, target, yaw)
        target = np.asarray(zone.center[:2]) + heading * self.STANDOFF
        return _station_over(target, yaw, self.layout.primary_side)

    def _after_reset(self, sample: EpisodeSample) -> None:
        if self.two_hand:  # the zone around both palms (the base reset set the one-hand zone)
            self.zone = self.surgeon.handover_zone(2)
        super()._after_reset(sample)
        self._violated = False
        self._held_steps = 0

    def _after_step(self) -> None:
        self._violated |= omega_violation(self.omega, self.zone, self.data.xpos[self._robot_bodies])
        self._held_steps = self._delivery(self._held_steps).held_steps

    def _check(self) -> HandoverCheck | TwoHandHandoverCheck:
        # The count was advanced by this step's _after_step; re-evaluate the state with the count
        # up to the previous step, which gives the same record.
        return self._delivery(max(self._held_steps - 1, 0))

    def _delivery(self, held_before: int) -> HandoverCheck | TwoHandHandoverCheck:
        body, geoms = self.object_ids(self.held)
        if self.two_hand:
            surgeon_hands = (self.surgeon_hand_geoms["left"], self.surgeon_hand_geoms["right"])
            return two_hand_handover_check(
                self.data, body, geoms, self._held_half, self.holding_geoms(), self._palm_sites,
                surgeon_hands, self.surgeon_geoms, self.zone, self._violated, held_before,
            )  # fmt: skip
        return handover_check(
            self.data, body, geoms, self.hand_geoms(), self.surgeon_hand_geoms["right"], self.surgeon_geoms,
            self.zone, self._violated, held_before,
        )  # fmt: skip


GRASP_TASKS: tuple[str, ...] = tuple(f"grasp_{name}" for name in OBJECT_CLASS_NAMES)
