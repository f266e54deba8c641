"""The operating room: the G1, three tables, the seven object classes, the surgeon, two fill lights
and the global (ZED 2i) camera, built with MjSpec into one model.

World frame: z up, floor at z = 0; the default layout puts the sterile table at x = -2.6 m, the
handover table at the origin's +x side and the operating table 2.9 m further along +y, with the
surgeon at its near side (see :mod:`roboassist_vla.sim.scene.tables`). The global camera stands
behind the robot's side of the room and sees all three tables.

Robot base, two modes (``G1Config.floating_base``):

- mocap (``False``, the per-skill tasks): held in place the pelvis is the "fixed base" of
  manipulation at a table; moved, it is the kinematic base of the workflow environment. The lower
  body and waist are held in the standing pose by the environment's joint PD, the robot's bodies
  are gravity-compensated (the real G1's arm controllers do the same) and its feet do not touch
  the floor.
- walking (``True``): the stock free joint and foot-floor contacts, no compensation, for the RL
  locomotion policy of :mod:`roboassist_vla.control` (deployment and the navigation demo).

Collision groups (contype / conaffinity bits): see :mod:`roboassist_vla.sim.scene.objects`. This
builder sets the Inspire hands' bits to meet objects, tables and the surgeon, not each other.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco
import numpy as np

from roboassist_vla.sim.cameras import GLOBAL_CAMERA, CameraPlacement, add_camera
from roboassist_vla.sim.exceptions import ConfigError
from roboassist_vla.sim.physics import set_physics_options
from roboassist_vla.sim.robot import PELVIS_HEIGHT, G1Config, G1Model, compile_spec, load_g1_spec
from roboassist_vla.sim.scene.objects import (
    HAND_CONAFFINITY,
    HAND_CONTYPE,
    OBJECT_CLASS_NAMES,
    ObjectInfo,
    add_object,
    object_class,
)
from roboassist_vla.sim.scene.randomization import (
    EpisodeSample,
    NominalModelValues,
    RandomizationConfig,
    SpawnRegion,
    apply_episode,
    check_episode,
    sample_episode,
)
from roboassist_vla.sim.scene.scene_validity import SceneCheck
from roboassist_vla.sim.scene.surgeon import (
    WORKING,
    SurgeonConfig,
    SurgeonInfo,
    add_surgeon,
    forward_kinematics,
)
from roboassist_vla.sim.scene.tables import (
    TABLE_NAMES,
    TableConfig,
    TableInfo,
    TableLayout,
    add_table,
)
from roboassist_vla.sim.stage import add_backdrop, add_fill_lights, look_at

FILL_LIGHTS: tuple[str, ...] = ("fill_light_left", "fill_light_right")
# Where, in the pelvis frame, the right hand works most comfortably at table height (m): the grasp
# task spawns its target around it and stations are chosen to bring it over their work spot.
RIGHT_HAND_REACH = (0.36, -0.12)
# Objects not in an episode's spawn set wait on the floor out of every camera's view.
_PARKING_ORIGIN = (-6.0, -6.0)


def _default_global_camera() -> CameraPlacement:
    return look_at((-1.3, -3.3, 3.0), (-0.9, 1.1, 0.55), fovy=62.0)


@dataclass
class OperatingRoomConfig:
    """Everything the builder needs.

    Attributes:
        robot: the G1. With ``floating_base=False`` (per-skill tasks) the pelvis is a mocap body,
            placed or moved kinematically, and the robot is gravity-compensated; with ``True``
            (walking, deployment) it keeps its free joint and foot contacts for the locomotion
            policy, and ``timestep`` must divide the policy's 20 ms tick (e.g. 0.002 s).
        tables: the three tables' sizes and layout.
        surgeon: surgeon placement, size and protected-region parameters.
        objects: object classes present in the scene (one instance each, body named after the class).
        global_camera: the ZED 2i's placement (world frame).
        timestep: physics step, s.
        station_distance: gap between a table edge and the robot's pelvis at a station, m.
        randomization: domain randomization ranges.
    """

    robot: G1Config = field(default_factory=lambda: G1Config(floating_base=False))
    tables: TableLayout = field(default_factory=TableLayout)
    surgeon: SurgeonConfig = field(default_factory=SurgeonConfig)
    objects: tuple[str, ...] = OBJECT_CLASS_NAMES
    global_camera: CameraPlacement = field(default_factory=_default_global_camera)
    timestep: float = 1.0 / 480.0
    station_distance: float = 0.2
    randomization: RandomizationConfig = field(default_factory=RandomizationConfig)

    def __post_init__(self) -> None:
        for name in self.objects:
            object_class(name, "scene.objects")
        if len(set(self.objects)) != len(self.objects):
            raise ConfigError("scene.objects", self.objects, "each class at most once")
        if not 1e-4 <= self.timestep <= 0.01:
            raise ConfigError("scene.timestep", self.timestep, "a physics step in [1e-4, 0.01] s")
        if self.global_camera.body != "world":
            raise ConfigError("scene.global_camera.body", self.global_camera.body, "'world'")


@dataclass(frozen=True)
class Station:
    """A robot base pose on the floor: pelvis (x, y) in m and heading yaw in rad."""

    x: float
    y: float
    yaw: float

    def to_world(self, local_xy: tuple[float, float]) -> np.ndarray:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return np.array(
            [self.x + c * local_xy[0] - s * local_xy[1], self.y + s * local_xy[0] + c * local_xy[1]]
        )


def table_station(table: TableConfig, distance: float, along: float = 0.0) -> Station:
    """Facing ``table`` from its -y (table frame) long side, ``distance`` m from the edge, ``along`` m
    from the middle along the edge."""
    xy = table.to_world((along, -(table.width / 2.0 + distance)))
    return Station(float(xy[0]), float(xy[1]), table.yaw + math.pi / 2.0)


def station_reaching(target_xy: np.ndarray, yaw: float) -> Station:
    """The base pose of heading ``yaw`` that puts :data:`RIGHT_HAND_REACH` over ``target_xy``."""
    c, s = math.cos(yaw), math.sin(yaw)
    rx, ry = RIGHT_HAND_REACH
    return Station(float(target_xy[0] - (c * rx - s * ry)), float(target_xy[1] - (s * rx + c * ry)), yaw)


@dataclass
class SceneInfo:
    """What a compiled operating room contains, by name, plus the nominal values randomization
    starts from.

    Attributes:
        config: the config it was built from.
        robot: the G1's part names; ``robot.cameras`` includes the global camera.
        tables: table name -> :class:`TableInfo` (nominal poses).
        objects: class name -> :class:`ObjectInfo` (every class of ``config.objects``).
        surgeon: the surgeon's part names.
        robot_bodies: every body of the robot (pelvis subtree).
        robot_geoms: every colliding geom of the robot, hands included.
        nominal: the unrandomized model values.
        parking: class name -> where an unused object waits (world, m).
    """

    config: OperatingRoomConfig
    robot: G1Model
    tables: dict[str, TableInfo]
    objects: dict[str, ObjectInfo]
    surgeon: SurgeonInfo
    robot_bodies: tuple[str, ...]
    robot_geoms: tuple[str, ...]
    nominal: NominalModelValues | None = None
    parking: dict[str, tuple[float, float, float]] = field(default_factory=dict)

    @property
    def cameras(self) -> tuple[str, ...]:
        return self.robot.cameras

    def table_configs(self) -> dict[str, TableConfig]:
        return {name: t.config for name, t in self.tables.items()}

    def sample(
        self,
        rng: np.random.Generator,
        on_table: tuple[str, ...] | None = None,
        regions: dict[str, SpawnRegion] | None = None,
        seed: int | None = None,
    ) -> EpisodeSample:
        """Draw an episode; ``on_table`` are the classes spawned (default all), the rest stay parked."""
        names = self.config.objects if on_table is None else on_table
        classes = {n: self.objects[n].cls for n in names}
        return sample_episode(
            rng, self.config.randomization, self.table_configs(), classes, regions, len(FILL_LIGHTS), seed
        )

    def check(
        self,
        sample: EpisodeSample,
        regions: dict[str, SpawnRegion] | None = None,
        min_gap: float | None = None,
    ) -> SceneCheck:
        """Whether ``sample`` (drawn by :meth:`sample` with ``regions``) is a valid scene, and why not
        (:func:`check_episode`; ``min_gap``: the config's ``randomization.min_target_gap``)."""
        gap = self.config.randomization.min_target_gap if min_gap is None else min_gap
        classes = {n: o.cls for n, o in self.objects.items()}
        return check_episode(sample, classes, self.table_configs(), regions, gap)

    def apply(self, model: mujoco.MjModel, sample: EpisodeSample) -> None:
        """Write ``sample`` into ``model`` (see :func:`apply_episode`); unused objects go to parking."""
        assert self.nominal is not None
        for name, pos in self.parking.items():
            if name not in sample.objects:
                adr = model.jnt_qposadr[model.joint(self.objects[name].joint).id]
                model.qpos0[adr : adr + 7] = [*pos, 1.0, 0.0, 0.0, 0.0]
        apply_episode(
            model, sample, self.nominal,
            {n: o.joint for n, o in self.objects.items()}, {n: o.body_geoms for n, o in self.objects.items()},
        )  # fmt: skip


def _subtree_bodies(body: mujoco.MjsBody) -> list[mujoco.MjsBody]:
    out = [body]
    for child in body.bodies:
        out += _subtree_bodies(child)
    return out


def _prepare_robot(spec: mujoco.MjSpec, robot: G1Model, walking: bool) -> tuple[list[str], list[str]]:
    """Hand collision bits; unless ``walking``, also a mocap base with gravity compensation and the
    feet off the floor. Returns the robot's body names and colliding geom names."""
    pelvis = spec.body("pelvis")
    bodies = _subtree_bodies(pelvis)
    hand_geoms = set(robot.left_hand.geoms + robot.right_hand.geoms)
    geoms: list[str] = []
    for body in bodies:
        for geom in body.geoms:
            if geom.name in hand_geoms:
                geom.contype, geom.conaffinity = HAND_CONTYPE, HAND_CONAFFINITY
            if geom.contype or geom.conaffinity:
                geoms.append(geom.name)
    if walking:  # the locomotion policy balances a free, uncompensated body on its feet
        return [b.name for b in bodies], geoms
    pelvis.mocap = True
    for body in bodies:
        body.gravcomp = 1.0
    for pair in list(spec.pairs):  # the stock foot-floor pairs
        spec.delete(pair)
    for side in ("left", "right"):
        spec.add_exclude(bodyname1="world", bodyname2=f"{side}_ankle_roll_link")
    return [b.name for b in bodies], geoms


def build_operating_room(
    cfg: OperatingRoomConfig | None = None, seed: int | None = None
) -> tuple[mujoco.MjModel, SceneInfo]:
    """Compile the scene. With ``seed``, the model's reset state (``mj_resetData``) is that seed's
    randomized episode (all objects on the sterile table); without, the nominal scene.

    Raises:
        ConfigError: a bad config field (named in the message).
        AssetError: a robot asset is missing or corrupt.
    """
    cfg = cfg or OperatingRoomConfig()
    spec, robot = load_g1_spec(cfg.robot)
    spec.modelname = "roboassist_operating_room"
    set_physics_options(spec, cfg.timestep)
    robot_bodies, robot_geoms = _prepare_robot(spec, robot, walking=cfg.robot.floating_base)
    add_fill_lights(spec)
    add_backdrop(spec)

    tables = {name: add_table(spec, name, table) for name, table in cfg.tables.tables().items()}
    objects: dict[str, ObjectInfo] = {}
    parking: dict[str, tuple[float, float, float]] = {}
    for i, name in enumerate(cfg.objects):
        cls = object_class(name)
        spot = (_PARKING_ORIGIN[0] + 0.5 * i, _PARKING_ORIGIN[1], cls.rest_height + 0.001)
        objects[name] = add_object(spec, cls, name, spot)
        parking[name] = spot

    surgeon_xy, facing = cfg.surgeon.resolve(cfg.tables.operating_table)
    surgeon = add_surgeon(
        spec,
        forward_kinematics(WORKING, surgeon_xy, facing, cfg.surgeon.dims, cfg.surgeon.height_offset),
        cfg.surgeon.dims,
    )
    add_camera(spec, GLOBAL_CAMERA, cfg.global_camera)
    model = compile_spec(spec)

    info = SceneInfo(
        config=cfg,
        robot=G1Model(**{**robot.__dict__, "cameras": (GLOBAL_CAMERA, *robot.cameras)}),
        tables=tables, objects=objects, surgeon=surgeon, robot_bodies=tuple(robot_bodies),
        robot_geoms=tuple(robot_geoms), parking=parking,
    )  # fmt: skip
    info.nominal = NominalModelValues.of(model, FILL_LIGHTS, GLOBAL_CAMERA, TABLE_NAMES)
    if seed is not None:
        info.apply(model, info.sample(np.random.default_rng(seed), seed=seed))
    return model, info


def set_base_pose(model: mujoco.MjModel, data: mujoco.MjData, station: Station) -> None:
    """Put the robot's (mocap) pelvis at ``station``, at standing height.

    Raises:
        ConfigError: the scene was built with a walking (floating) base, which the locomotion
            controller places instead (``G1Config.base_pos`` / ``base_yaw`` and ``reset``).
    """
    mocap = model.body_mocapid[model.body("pelvis").id]
    if mocap < 0:
        raise ConfigError("robot.floating_base", True, "False for a kinematically placed (mocap) base")
    data.mocap_pos[mocap] = [station.x, station.y, PELVIS_HEIGHT]
    data.mocap_quat[mocap] = [math.cos(station.yaw / 2), 0.0, 0.0, math.sin(station.yaw / 2)]


__all__ = [
    "RIGHT_HAND_REACH",
    "OperatingRoomConfig",
    "SceneInfo",
    "Station",
    "build_operating_room",
    "set_base_pose",
    "station_reaching",
    "table_station",
]
