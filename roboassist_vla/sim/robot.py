"""The Unitree G1 (29 body DoF) with dexterous hands and onboard cameras, built with MjSpec.

The stock MJCF (``holosoma`` 0.0.3, see :mod:`roboassist_vla.sim.assets`) gives the body: 29 torque
motors in the order left leg 6, right leg 6, waist 3, left arm 7, right arm 7, a floating base,
primitive collision geometry and foot-floor contact pairs (which is why a geom named ``floor`` must
exist). This module swaps the hands (:mod:`roboassist_vla.sim.hands`), adds the head and wrist
cameras and, for fixed-base manipulation work, can weld the pelvis in place. Positions in metres,
angles in radians, masses in kilograms.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco

from roboassist_vla.sim.assets import MeshQuality, locate_g1_assets, mesh_file_in_error
from roboassist_vla.sim.cameras import (
    HEAD_CAMERA,
    LEFT_WRIST_CAMERA,
    RIGHT_WRIST_CAMERA,
    RobotCameras,
    add_camera,
)
from roboassist_vla.sim.exceptions import AssetError, ConfigError
from roboassist_vla.sim.hands import HAND_BUILDERS, HandModel

_LEG = ("hip_pitch", "hip_roll", "hip_yaw", "knee", "ankle_pitch", "ankle_roll")
_ARM = ("shoulder_pitch", "shoulder_roll", "shoulder_yaw", "elbow", "wrist_roll", "wrist_pitch", "wrist_yaw")

LEFT_LEG_JOINTS = tuple(f"left_{j}_joint" for j in _LEG)
RIGHT_LEG_JOINTS = tuple(f"right_{j}_joint" for j in _LEG)
WAIST_JOINTS = ("waist_yaw_joint", "waist_roll_joint", "waist_pitch_joint")
LEFT_ARM_JOINTS = tuple(f"left_{j}_joint" for j in _ARM)
RIGHT_ARM_JOINTS = tuple(f"right_{j}_joint" for j in _ARM)
# The Unitree SDK / holosoma order: every body-joint array in the project uses it.
G1_BODY_JOINTS: tuple[str, ...] = (
    *LEFT_LEG_JOINTS, *RIGHT_LEG_JOINTS, *WAIST_JOINTS, *LEFT_ARM_JOINTS, *RIGHT_ARM_JOINTS,
)  # fmt: skip
PELVIS_HEIGHT = 0.793  # standing pelvis height of the stock model, m
FLOOR_GEOM = "floor"


@dataclass
class G1Config:
    """How to build the robot.

    Attributes:
        hand: hand model, a key of :data:`roboassist_vla.sim.hands.HAND_BUILDERS`.
        mesh_quality: ``"decimated"`` (fast CPU rendering, default) or ``"original"`` visual meshes.
        floating_base: keep the free joint (walking); ``False`` welds the pelvis at ``base_pos``.
        base_pos: initial pelvis position in the world, m.
        base_yaw: initial heading about +z, rad.
        cameras: onboard camera placements; ``onboard_cameras=False`` omits them.
    """

    hand: str = "inspire"
    mesh_quality: MeshQuality = "decimated"
    floating_base: bool = True
    base_pos: tuple[float, float, float] = (0.0, 0.0, PELVIS_HEIGHT)
    base_yaw: float = 0.0
    onboard_cameras: bool = True
    cameras: RobotCameras = field(default_factory=RobotCameras)

    def __post_init__(self) -> None:
        if self.hand not in HAND_BUILDERS:
            raise ConfigError("robot.hand", self.hand, f"one of {sorted(HAND_BUILDERS)}")
        if self.mesh_quality not in ("decimated", "original"):
            raise ConfigError("robot.mesh_quality", self.mesh_quality, "'decimated' or 'original'")


@dataclass(frozen=True)
class G1Model:
    """Names of the robot's parts in a compiled model (what controllers and recorders index by)."""

    body_joints: tuple[str, ...]
    body_actuators: tuple[str, ...]
    left_hand: HandModel
    right_hand: HandModel
    cameras: tuple[str, ...]

    @property
    def hand_actuators(self) -> tuple[str, ...]:
        return self.left_hand.actuators + self.right_hand.actuators

    @property
    def actuators(self) -> tuple[str, ...]:
        return self.body_actuators + self.hand_actuators


def _strip_stock_hand(spec: mujoco.MjSpec, side: str) -> None:
    """Remove the rubber hand's visual mesh and collision capsule from ``<side>_wrist_yaw_link``."""
    for geom in list(spec.body(f"{side}_wrist_yaw_link").geoms):
        if geom.meshname == f"{side}_rubber_hand" or geom.name == f"{side}_hand_collision":
            spec.delete(geom)
    site = spec.site(f"{side}_palm")
    if site is not None:
        spec.delete(site)


def _drop_duplicate_visuals(spec: mujoco.MjSpec) -> int:
    """Delete visual mesh geoms that repeat another one exactly (same body, mesh, pose).

    The stock MJCF draws a few meshes twice (pelvis contour, hip links); on a CPU rasterizer every
    triangle costs, and a coincident copy adds nothing to the image. Returns how many went.
    """
    seen: set[tuple] = set()
    dropped = 0
    for geom in list(spec.geoms):
        if not geom.meshname or geom.contype or geom.conaffinity:
            continue
        key = (geom.parent.name, geom.meshname, tuple(geom.pos), tuple(geom.quat))
        if key in seen:
            spec.delete(geom)
            dropped += 1
        seen.add(key)
    return dropped


def load_g1_spec(cfg: G1Config) -> tuple[mujoco.MjSpec, G1Model]:
    """The G1 MjSpec per ``cfg``, with a ``floor`` plane, ready for a scene to add to.

    Raises:
        AssetError: a model file is missing or corrupt (the message names it).
    """
    assets = locate_g1_assets(cfg.mesh_quality)
    try:
        spec = mujoco.MjSpec.from_file(str(assets.xml))
    except ValueError as err:
        raise AssetError(assets.xml, str(err).splitlines()[0]) from err
    spec.meshdir = str(assets.meshdir)
    _drop_duplicate_visuals(spec)
    spec.modelname = "g1_29dof_roboassist"
    # A finite 20 x 20 m floor with a 1 m render grid: MuJoCo draws a plane as a grid of quads at
    # the third size's spacing, and the stock 5 cm grid was the costliest thing in every frame.
    spec.worldbody.add_geom(
        name=FLOOR_GEOM, type=mujoco.mjtGeom.mjGEOM_PLANE, size=[10.0, 10.0, 1.0], rgba=[0.36, 0.42, 0.45, 1]
    )

    pelvis = spec.body("pelvis")
    pelvis.pos = list(cfg.base_pos)
    half = cfg.base_yaw / 2.0
    pelvis.quat = [math.cos(half), 0.0, 0.0, math.sin(half)]
    if not cfg.floating_base:
        spec.delete(spec.joint("floating_base_joint"))

    hands: dict[str, HandModel] = {}
    for side in ("left", "right"):
        if cfg.hand != "rubber":
            _strip_stock_hand(spec, side)
        hands[side] = HAND_BUILDERS[cfg.hand](spec, spec.body(f"{side}_wrist_yaw_link"), side)

    cameras: tuple[str, ...] = ()
    if cfg.onboard_cameras:
        for name, placement in (
            (HEAD_CAMERA, cfg.cameras.head),
            (LEFT_WRIST_CAMERA, cfg.cameras.left_wrist),
            (RIGHT_WRIST_CAMERA, cfg.cameras.right_wrist),
        ):
            add_camera(spec, name, placement)
        cameras = (HEAD_CAMERA, LEFT_WRIST_CAMERA, RIGHT_WRIST_CAMERA)

    names = G1Model(
        body_joints=G1_BODY_JOINTS,
        body_actuators=G1_BODY_JOINTS,  # the stock motors are named after their joints
        left_hand=hands["left"],
        right_hand=hands["right"],
        cameras=cameras,
    )
    return spec, names


def compile_spec(spec: mujoco.MjSpec) -> mujoco.MjModel:
    """Compile, turning MuJoCo's multi-line asset errors into one-line :class:`AssetError`."""
    try:
        return spec.compile()
    except ValueError as err:
        message = str(err)
        bad_file = mesh_file_in_error(message)
        if bad_file is not None:
            detail = message.splitlines()[-1].split(":", 1)[-1].strip()
            raise AssetError(bad_file, f"unreadable ({detail})") from err
        raise
