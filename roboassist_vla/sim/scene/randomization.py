"""Domain randomization of the operating room, all drawn from one seed.

An :class:`EpisodeSample` is everything that varies between episodes: table pose jitter, where each
object lies on the sterile table (position and yaw), object colours within their class palette,
fill-light intensity and direction, the surgeon's height and working arm posture, and the global
camera's pose. :func:`sample_episode` draws it from a ``numpy.random.Generator`` in a fixed order (so
the same seed gives the same episode, bit for bit); :func:`apply_episode` writes it into a compiled
model without recompiling (static body poses, geom colours, lights, camera pose, ``qpos0``).
Lengths in metres, angles in radians.

Scenes that leave a grasp target ungraspable (:mod:`~roboassist_vla.sim.scene.scene_validity`: a
distractor touching it, objects overlapping, ...) are rejected: the object placement alone is drawn
again, from a stream derived from the generator's state at the start (``jumped``), so the generator
itself advances exactly as for the first draw. A seed whose first draw is valid thus gives the
episode it gave before rejection existed, bit for bit, and so do the generator's later draws (the
surgeon's script) for every seed.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field, replace

import mujoco
import numpy as np

from roboassist_vla.sim.exceptions import ConfigError, InvalidSceneError, PlacementError
from roboassist_vla.sim.scene.objects import ObjectClass, footprint_half_extents
from roboassist_vla.sim.scene.scene_validity import (
    MIN_TARGET_GAP_M,
    GraspArea,
    Placement,
    SceneCheck,
    check_scene,
)
from roboassist_vla.sim.scene.surgeon import WORKING, ArmPose, SurgeonPose
from roboassist_vla.sim.scene.tables import STERILE_TABLE, TableConfig

_MAX_TRIES = 200


@dataclass
class RandomizationConfig:
    """Ranges of every randomized quantity; ``enabled=False`` gives the nominal scene for any seed
    (objects still get distinct, seeded spots on the table).

    Attributes:
        object_yaw: draw object yaw uniformly in [-pi, pi) (else 0).
        colours: draw body colours from each class palette (else the first colour).
        light_diffuse: range of the fill lights' diffuse intensity (grey level in [0, 1]).
        light_direction_jitter: per-component noise added to the lights' direction vectors.
        table_xy_jitter: max table shift along x and y, m.
        table_yaw_jitter: max table turn, rad.
        surgeon_height: range of the surgeon's stature change (limb lengths scale, feet on the floor), m.
        surgeon_arm_jitter: max change of each working-posture arm angle, rad.
        camera_pos_jitter: max global-camera shift along each axis, m.
        camera_rot_jitter: max global-camera rotation, rad.
        table_edge_margin: objects keep this far inside the table edge, m.
        reject_invalid: redraw the object placement of a scene that fails
            :func:`~roboassist_vla.sim.scene.scene_validity.check_scene` (``False``: the first draw, valid
            or not, as before rejection existed).
        min_target_gap: the gap a grasp target keeps to every other object's footprint, m.
        max_scene_tries: draws of the object placement (the first included) before
            :class:`~roboassist_vla.sim.exceptions.InvalidSceneError`.
    """

    enabled: bool = True
    object_yaw: bool = True
    colours: bool = True
    light_diffuse: tuple[float, float] = (0.4, 0.7)
    light_direction_jitter: float = 0.25
    table_xy_jitter: float = 0.03
    table_yaw_jitter: float = 0.03
    surgeon_height: tuple[float, float] = (-0.06, 0.06)
    surgeon_arm_jitter: float = 0.08
    camera_pos_jitter: float = 0.04
    camera_rot_jitter: float = 0.02
    table_edge_margin: float = 0.03
    reject_invalid: bool = True
    min_target_gap: float = MIN_TARGET_GAP_M
    max_scene_tries: int = 100

    def __post_init__(self) -> None:
        lo, hi = self.light_diffuse
        if not 0.0 <= lo <= hi <= 1.0:
            raise ConfigError("randomization.light_diffuse", self.light_diffuse, "0 <= low <= high <= 1")
        for name in ("table_xy_jitter", "table_yaw_jitter", "surgeon_arm_jitter", "camera_pos_jitter",
                     "camera_rot_jitter", "light_direction_jitter", "table_edge_margin",
                     "min_target_gap"):  # fmt: skip
            if getattr(self, name) < 0.0:
                raise ConfigError(f"randomization.{name}", getattr(self, name), "a non-negative value")
        if self.max_scene_tries < 1:
            raise ConfigError("randomization.max_scene_tries", self.max_scene_tries, "at least 1")


@dataclass(frozen=True)
class SpawnRegion:
    """Where to put one object: a world-frame (x, y) centre and half extents (m), on ``table``.
    The object's footprint is kept inside the table top.

    ``squared_yaw``: the object lies squared with the table, its yaw within this many rad of the
    table's, and the table keeps its footprint box turned that far (tighter than its footprint disc:
    an oblong object can lie nearer the edge); ``None``: any yaw (uniform in [-pi, pi)), disc footprint.
    ``clear_radius``: objects placed after it keep out of a disc of this radius around it (m; ``None``:
    its footprint disc), e.g. room for the hands that grasp it.
    """

    table: str
    center: tuple[float, float]
    half_extents: tuple[float, float] = (0.0, 0.0)
    squared_yaw: float | None = None
    clear_radius: float | None = None


@dataclass(frozen=True)
class ObjectPose:
    """World position of an object's origin (m) and its yaw about +z (rad)."""

    pos: tuple[float, float, float]
    yaw: float

    def qpos(self) -> np.ndarray:
        """The 7 free-joint coordinates (position, wxyz quaternion)."""
        return np.array([*self.pos, math.cos(self.yaw / 2), 0.0, 0.0, math.sin(self.yaw / 2)])


@dataclass(frozen=True)
class EpisodeSample:
    """One episode's randomized world (see the module docstring)."""

    seed: int | None
    tables: dict[str, TableConfig]
    objects: dict[str, ObjectPose]
    colours: dict[str, tuple[float, float, float, float]]
    light_diffuse: tuple[float, ...]
    light_dirs: tuple[tuple[float, float, float], ...]
    surgeon_height: float
    surgeon_working: SurgeonPose
    camera_shift: tuple[float, float, float]
    camera_rotation: tuple[float, float, float, float]
    placement_draws: int = 1  # object placements drawn until a valid scene (1: the first draw)


def _jitter_tables(
    tables: dict[str, TableConfig], cfg: RandomizationConfig, rng: np.random.Generator
) -> dict[str, TableConfig]:
    out = {}
    for name, table in tables.items():
        d = rng.uniform(-1.0, 1.0, size=3) * [cfg.table_xy_jitter, cfg.table_xy_jitter, cfg.table_yaw_jitter]
        if not cfg.enabled:
            d[:] = 0.0
        center = (table.center[0] + float(d[0]), table.center[1] + float(d[1]))
        out[name] = replace(table, center=center, yaw=table.yaw + float(d[2]))
    return out


def _clamp_to_table(table: TableConfig, xy: np.ndarray, reach: float | np.ndarray) -> np.ndarray:
    """Move ``xy`` (world) so that a footprint reaching ``reach`` (m: a disc's radius, or the half
    extents along the table's x and y) around it lies on the table top."""
    local = table.rotation().T @ (xy - np.asarray(table.center))
    room = np.maximum(table.half_extents - reach, 0.0)
    return table.to_world(np.clip(local, -room, room))


def turned_half_extents(half: tuple[float, float], max_yaw: float) -> np.ndarray:
    """Half extents (m) along the unturned x and y of a ``half`` box turned by any yaw in
    [-max_yaw, max_yaw] (rad): each extent is h_a cos t + h_b sin t, largest at ``max_yaw`` or where
    it peaks (t = atan(h_b / h_a))."""
    out = []
    for a, b in ((half[0], half[1]), (half[1], half[0])):
        t = min(max_yaw, math.atan2(b, a))
        out.append(a * math.cos(t) + b * math.sin(t))
    return np.array(out)


def _anywhere(tables: dict[str, TableConfig]) -> SpawnRegion:
    """The region of an object without one: the whole sterile table."""
    return SpawnRegion(STERILE_TABLE, tables[STERILE_TABLE].center, tuple(tables[STERILE_TABLE].half_extents))


def _placements(
    objects: dict[str, ObjectPose],
    classes: dict[str, ObjectClass],
    tables: dict[str, TableConfig],
    regions: dict[str, SpawnRegion],
) -> dict[str, Placement]:
    """The scene as :func:`check_scene` reads it: the objects with a region are the grasp targets."""
    out = {}
    for name, pose in objects.items():
        region = regions.get(name)
        table = region.table if region is not None else STERILE_TABLE
        area = None if region is None else GraspArea(region.center, region.half_extents, region.clear_radius)
        out[name] = Placement(classes[name], pose.pos[:2], pose.yaw, table, tables[table], area)
    return out


def _place_objects(
    classes: dict[str, ObjectClass],
    tables: dict[str, TableConfig],
    regions: dict[str, SpawnRegion],
    cfg: RandomizationConfig,
    rng: np.random.Generator,
) -> dict[str, ObjectPose]:
    """Non-overlapping spots for every object: the ones with a region first, then the rest anywhere on
    the sterile table, largest first (rejection sampling of footprint discs)."""
    placed: list[tuple[np.ndarray, float, str]] = []
    poses: dict[str, ObjectPose] = {}
    order = [n for n in classes if n in regions]
    order += sorted((n for n in classes if n not in regions), key=lambda n: -classes[n].footprint_radius)
    for name in order:
        cls = classes[name]
        region = regions.get(name) or _anywhere(tables)
        if region.table not in tables:
            raise ConfigError("spawn.table", region.table, f"one of {list(tables)}")
        table = tables[region.table]
        squared = region.squared_yaw
        footprint = cls.footprint_radius if squared is None else turned_half_extents(
            footprint_half_extents(cls), squared if cfg.object_yaw and cfg.enabled else 0.0)  # fmt: skip
        for _ in range(_MAX_TRIES):
            xy = np.asarray(region.center) + rng.uniform(-1.0, 1.0, 2) * np.asarray(region.half_extents)
            xy = _clamp_to_table(table, xy, footprint + cfg.table_edge_margin)
            if all(np.linalg.norm(xy - p) >= r + cls.footprint_radius for p, r, _ in placed):
                break
        else:
            raise PlacementError(list(classes), region.table, name)
        yaw = 0.0
        if cfg.object_yaw and cfg.enabled:  # one draw either way: the stream of the next objects is kept
            yaw = float(rng.uniform(-math.pi, math.pi)) if squared is None else (
                table.yaw + float(rng.uniform(-squared, squared)))  # fmt: skip
        keep_out = cls.footprint_radius if region.clear_radius is None else region.clear_radius
        placed.append((xy, keep_out, name))
        # 1 mm above the top: the object settles onto it in the first steps instead of starting in
        # penetration.
        poses[name] = ObjectPose((float(xy[0]), float(xy[1]), table.height + cls.rest_height + 0.001), yaw)
    return poses


def sample_episode(
    rng: np.random.Generator,
    cfg: RandomizationConfig,
    tables: dict[str, TableConfig],
    classes: dict[str, ObjectClass],
    regions: dict[str, SpawnRegion] | None = None,
    n_lights: int = 2,
    seed: int | None = None,
) -> EpisodeSample:
    """Draw one episode; the draws happen in a fixed order, so equal generators give equal samples.

    ``regions`` pins chosen objects (by class name) to a spawn region (e.g. the grasp target in the
    robot's reach); the table poses in ``regions`` are nominal and move with the table jitter. An
    object with a region is a grasp target for :func:`check_scene`. With ``cfg.reject_invalid`` the
    generator's bit generator must have ``jumped()`` (PCG64, NumPy's and gymnasium's default).

    Raises:
        PlacementError: (``reject_invalid=False``) no free spot for an object.
        InvalidSceneError: (``reject_invalid=True``) no valid scene in ``cfg.max_scene_tries`` draws.
    """
    # The redraws' stream: the generator's state jumped far ahead, taken before any draw (it leaves
    # the generator as it is).
    redraws = np.random.Generator(rng.bit_generator.jumped()) if cfg.reject_invalid else None
    jittered = _jitter_tables(tables, cfg, rng)
    moved_regions = _moved_regions(regions or {}, tables, jittered)
    try:
        objects: dict[str, ObjectPose] | PlacementError = _place_objects(
            classes, jittered, moved_regions, cfg, rng
        )
    except PlacementError as exc:
        if redraws is None:
            raise
        objects = exc  # redrawn below, like an invalid scene
    colours = {}
    for name, cls in classes.items():
        k = int(rng.integers(len(cls.palette)))
        colours[name] = cls.palette[k if cfg.colours and cfg.enabled else 0]
    diffuse = rng.uniform(*cfg.light_diffuse, size=n_lights)
    dir_noise = rng.uniform(-1.0, 1.0, size=(n_lights, 3)) * cfg.light_direction_jitter
    height = float(rng.uniform(*cfg.surgeon_height))
    arm_noise = rng.uniform(-1.0, 1.0, size=8) * cfg.surgeon_arm_jitter
    cam_shift = rng.uniform(-1.0, 1.0, size=3) * cfg.camera_pos_jitter
    axis = rng.normal(size=3)
    angle = float(rng.uniform(-1.0, 1.0)) * cfg.camera_rot_jitter
    if not cfg.enabled:
        diffuse[:] = np.mean(cfg.light_diffuse)
        dir_noise[:] = 0.0
        height, angle = 0.0, 0.0
        arm_noise[:] = 0.0
        cam_shift[:] = 0.0
    axis /= np.linalg.norm(axis)
    quat = (math.cos(angle / 2), *(axis * math.sin(angle / 2)).tolist())
    draws = 1
    if redraws is not None:
        objects, draws = _valid_objects(objects, classes, jittered, moved_regions, cfg, redraws)
    assert isinstance(objects, dict)
    working = SurgeonPose(
        WORKING.body_yaw,
        ArmPose(*(np.array(_arm(WORKING.left)) + arm_noise[:4]).tolist()),
        ArmPose(*(np.array(_arm(WORKING.right)) + arm_noise[4:]).tolist()),
    )
    return EpisodeSample(
        seed=seed, tables=jittered, objects=objects, colours=colours,
        light_diffuse=tuple(diffuse.tolist()), light_dirs=tuple(tuple(d) for d in dir_noise.tolist()),
        surgeon_height=height, surgeon_working=working, camera_shift=tuple(cam_shift.tolist()),
        camera_rotation=quat, placement_draws=draws,
    )  # fmt: skip


def _moved_regions(
    regions: dict[str, SpawnRegion], nominal: dict[str, TableConfig], jittered: dict[str, TableConfig]
) -> dict[str, SpawnRegion]:
    """``regions`` (given on the ``nominal`` tables) carried along with their table's jitter."""
    out = {}
    for name, region in regions.items():
        before, after = nominal[region.table], jittered[region.table]
        local = before.rotation().T @ (np.asarray(region.center) - np.asarray(before.center))
        out[name] = replace(region, center=tuple(after.to_world(local)))
    return out


def check_episode(
    sample: EpisodeSample,
    classes: dict[str, ObjectClass],
    tables: dict[str, TableConfig],
    regions: dict[str, SpawnRegion] | None = None,
    min_gap: float = MIN_TARGET_GAP_M,
) -> SceneCheck:
    """:func:`check_scene` of ``sample``'s objects, as :func:`sample_episode` checks them: ``tables``
    and ``regions`` are the nominal ones ``sample`` was drawn with (``classes``: at least the classes of
    ``sample.objects``)."""
    moved = _moved_regions({n: r for n, r in (regions or {}).items() if n in sample.objects}, tables,
                           sample.tables)  # fmt: skip
    classes = {n: classes[n] for n in sample.objects}
    return check_scene(_placements(sample.objects, classes, sample.tables, moved), min_gap)


def _valid_objects(
    first: dict[str, ObjectPose] | PlacementError,
    classes: dict[str, ObjectClass],
    tables: dict[str, TableConfig],
    regions: dict[str, SpawnRegion],
    cfg: RandomizationConfig,
    redraws: np.random.Generator,
) -> tuple[dict[str, ObjectPose], int]:
    """``first`` if it is a valid scene, else the first valid placement drawn from ``redraws`` (a
    :class:`PlacementError`: a placement that found no spot for an object); and how many placements
    were drawn (``first`` included)."""
    seen: Counter[str] = Counter()  # tries with a problem, by object
    last: dict[str, str] = {}
    for attempt in range(cfg.max_scene_tries):
        objects = first
        if attempt:
            try:
                objects = _place_objects(classes, tables, regions, cfg, redraws)
            except PlacementError as exc:
                objects = exc
        if isinstance(objects, PlacementError):
            problems = {objects.obj: f"no free spot for {objects.obj} on its table"}
        else:
            check = check_scene(_placements(objects, classes, tables, regions), cfg.min_target_gap)
            if check.valid:
                return objects, attempt + 1
            problems = {}
            for problem in check.problems:
                problems.setdefault(problem.obj, str(problem))
        seen.update(problems.keys())
        last.update(problems)
    obj, count = seen.most_common(1)[0]
    raise InvalidSceneError(obj, last[obj], count, cfg.max_scene_tries)


def _arm(arm: ArmPose) -> list[float]:
    return [arm.yaw, arm.flex, arm.elbow, arm.roll]


@dataclass
class NominalModelValues:
    """The compiled model's unrandomized values, so each episode is applied from the same baseline."""

    light_ids: np.ndarray
    light_dir: np.ndarray
    camera_id: int
    camera_pos: np.ndarray
    camera_quat: np.ndarray
    table_body_ids: dict[str, int] = field(default_factory=dict)

    @classmethod
    def of(cls, model: mujoco.MjModel, lights: tuple[str, ...], camera: str, tables: tuple[str, ...]):
        light_ids = np.array([model.light(n).id for n in lights])
        cam = model.camera(camera).id
        return cls(
            light_ids=light_ids, light_dir=model.light_dir[light_ids].copy(), camera_id=cam,
            camera_pos=model.cam_pos[cam].copy(), camera_quat=model.cam_quat[cam].copy(),
            table_body_ids={t: model.body(t).id for t in tables},
        )  # fmt: skip


def apply_episode(
    model: mujoco.MjModel,
    sample: EpisodeSample,
    nominal: NominalModelValues,
    object_joints: dict[str, str],
    object_body_geoms: dict[str, tuple[str, ...]],
) -> None:
    """Write ``sample`` into ``model`` (tables, colours, lights, camera, the objects' ``qpos0``)."""
    for name, body_id in nominal.table_body_ids.items():
        table = sample.tables[name]
        model.body_pos[body_id] = [*table.center, 0.0]
        model.body_quat[body_id] = [math.cos(table.yaw / 2), 0.0, 0.0, math.sin(table.yaw / 2)]
    for name, pose in sample.objects.items():
        adr = model.jnt_qposadr[model.joint(object_joints[name]).id]
        model.qpos0[adr : adr + 7] = pose.qpos()
    for name, rgba in sample.colours.items():
        for geom in object_body_geoms[name]:
            model.geom_rgba[model.geom(geom).id] = rgba
    for i, light in enumerate(nominal.light_ids):
        model.light_diffuse[light] = sample.light_diffuse[i]
        direction = nominal.light_dir[i] + np.asarray(sample.light_dirs[i])
        model.light_dir[light] = direction / np.linalg.norm(direction)
    cam = nominal.camera_id
    model.cam_pos[cam] = nominal.camera_pos + np.asarray(sample.camera_shift)
    quat = np.zeros(4)
    mujoco.mju_mulQuat(quat, np.asarray(sample.camera_rotation), nominal.camera_quat)
    model.cam_quat[cam] = quat
