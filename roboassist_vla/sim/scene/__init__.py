"""The operating-room scene: tables, objects, the surgeon, regions, randomization and the builder."""

from roboassist_vla.sim.scene.objects import OBJECT_CLASS_NAMES, OBJECT_CLASSES, ObjectClass, object_class
from roboassist_vla.sim.scene.operating_room import (
    OperatingRoomConfig,
    SceneInfo,
    Station,
    build_operating_room,
    set_base_pose,
    station_reaching,
    table_station,
)
from roboassist_vla.sim.scene.randomization import EpisodeSample, RandomizationConfig, SpawnRegion
from roboassist_vla.sim.scene.regions import Disc, HandoverZone, OrientedBox, ProtectedRegion
from roboassist_vla.sim.scene.surgeon import Surgeon, SurgeonConfig, SurgeonPose, SurgeonScript
from roboassist_vla.sim.scene.tables import TableConfig, TableLayout

__all__ = [
    "OBJECT_CLASSES",
    "OBJECT_CLASS_NAMES",
    "Disc",
    "EpisodeSample",
    "HandoverZone",
    "ObjectClass",
    "OperatingRoomConfig",
    "OrientedBox",
    "ProtectedRegion",
    "RandomizationConfig",
    "SceneInfo",
    "SpawnRegion",
    "Station",
    "Surgeon",
    "SurgeonConfig",
    "SurgeonPose",
    "SurgeonScript",
    "TableConfig",
    "TableLayout",
    "build_operating_room",
    "object_class",
    "set_base_pose",
    "station_reaching",
    "table_station",
]
