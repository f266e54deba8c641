"""Seeded workflow scenes for the camera table inventory: training labels and held-out scoring.

A scene is the deployment's world (:class:`~roboassist_vla.envs.workflow.WorkflowEnv`, kinematic
base, every object class on the sterile table) drawn from ``seed``, then (same seed) up to three
one-hand objects moved onto distinct handover-table slots (random yaw, a few cm off the slot centre)
and the robot put at a seeded station: facing the sterile table, facing the handover table, or away
at the operating-table staging pose, its arms in a seeded pose (down, or reaching over the table with
the hands in the head camera's view, fingers open to closed). The ground truth comes from MuJoCo:
each object's centre (the centre of its world bounding box), the table it lies on and the slot. The
segmentation render labels blobs here (training) and scores matches; the detector never sees it.

Seeds: training draws from :data:`TRAIN_SEEDS`, evaluation from :data:`EVAL_SEEDS` (disjoint).
Frames world; lengths m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from roboassist_vla.envs.workflow import WorkflowEnv
from roboassist_vla.perception.table_inventory.blobs import Blob
from roboassist_vla.perception.table_inventory.classifier import BACKGROUND
from roboassist_vla.perception.table_inventory.rgbd import RgbdFrame, RgbdRenderer
from roboassist_vla.perception.table_inventory.table_map import TableTop, table_at
from roboassist_vla.planner.vocabulary import HANDOVER_TABLE, STERILE_TABLE
from roboassist_vla.runtime.camera_perception import table_map
from roboassist_vla.runtime.work_stations import handover_staging, instrument_row
from roboassist_vla.sim.poses import apply_pose
from roboassist_vla.sim.scene.objects import OBJECT_CLASS_NAMES, object_class
from roboassist_vla.sim.scene.operating_room import OperatingRoomConfig, Station, set_base_pose, table_station

TRAIN_SEEDS = range(10_000, 20_000)
EVAL_SEEDS = range(0, 10_000)
LABEL_SHARE = 0.6  # a blob is an object's when this share of its pixels shows that object
ROBOT_POSES = ("sterile", "handover", "away")
P_REACHING = 0.6  # share of scenes with the arms over the table
FINGERS = ("index", "middle", "ring", "little")


@dataclass(frozen=True)
class TrueObject:
    """Ground truth of one object: centre (3,) m, table ('' off every table) and slot ('' none)."""

    name: str
    center: np.ndarray
    table: str
    slot: str


def scene_env() -> WorkflowEnv:
    """The env scenes are drawn in (build once, :func:`draw_scene` per seed)."""
    return WorkflowEnv(base="kinematic", obs_type="state", arms="both")


def start_env(objects: tuple[str, ...]) -> WorkflowEnv:
    """The deployment's world at its start with ``objects`` (``env.reset(seed)``): they lie in the
    instrument row along the sterile table's near edge, the others are parked, the robot stands at
    its start station facing the table, arms down (as ``runtime.deployment.Deployment`` builds it)."""
    sterile = OperatingRoomConfig().tables.sterile_table
    return WorkflowEnv(base="kinematic", obs_type="state", arms="both", on_table=objects,
                       spawn=instrument_row(sterile, objects))  # fmt: skip


def set_object_pose(env: WorkflowEnv, name: str, xy: np.ndarray, z: float, yaw: float) -> None:
    """Put object ``name`` at ``xy`` (world m), its origin at height ``z`` m, turned ``yaw`` rad, at rest
    (kinematically; call ``mj_forward`` before rendering)."""
    m, d = env.model, env.data
    body, _ = env.object_ids(name)
    adr = m.jnt_qposadr[m.body_jntadr[body]]
    d.qpos[adr : adr + 7] = [xy[0], xy[1], z, math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]
    d.qvel[m.jnt_dofadr[m.body_jntadr[body]] : m.jnt_dofadr[m.body_jntadr[body]] + 6] = 0.0


def arm_pose(rng: np.random.Generator) -> dict[str, float]:
    """A seeded pose of both arms and hands (rad): each arm down, or raised forward over the table."""
    pose: dict[str, float] = {}
    for side in ("left", "right"):
        reaching = rng.random() < P_REACHING
        pose[f"{side}_shoulder_pitch_joint"] = float(
            rng.uniform(-1.1, -0.3) if reaching else rng.uniform(-0.2, 0.2)
        )
        pose[f"{side}_elbow_joint"] = float(rng.uniform(-0.3, 1.0) if reaching else rng.uniform(0.0, 0.6))
        pose[f"{side}_wrist_pitch_joint"] = float(rng.uniform(-0.5, 0.5))
        closure = float(rng.uniform(0.0, 1.2))
        pose.update({f"{side}_hand_{f}_proximal_joint": closure for f in FINGERS})
        pose[f"{side}_hand_thumb_yaw_joint"] = float(rng.uniform(0.0, 1.0))
    return pose


def park_object(env: WorkflowEnv, name: str) -> None:
    """Move object ``name`` to its parking place on the floor, out of every camera's view."""
    x, y, z = env.scene.parking[name]
    set_object_pose(env, name, np.array([x, y]), z, 0.0)


def draw_scene(
    env: WorkflowEnv, seed: int, robot: str | None = None, moved: int | None = None, arms: bool = True
) -> str:
    """Reset ``env`` to scene ``seed`` (see the module docstring); returns the robot pose's name.
    ``robot``, ``moved`` (objects moved to the handover slots, 0-3) and ``arms`` (False: arms down)
    fix what the seed would otherwise draw."""
    env.reset(seed=seed)
    rng = np.random.default_rng(seed + 7_777_777)
    tables = {t.name: t for t in table_map(env)}
    handover = tables[HANDOVER_TABLE]
    one_hand = [n for n in OBJECT_CLASS_NAMES if object_class(n).hands == 1]
    count = int(rng.integers(0, 4))
    chosen = rng.choice(one_hand, size=count if moved is None else moved, replace=False)
    for obj, slot in zip(chosen, rng.permutation(len(handover.slots)), strict=False):
        area = handover.slots[int(slot)]
        jitter = rng.uniform(-1, 1, 2) * np.array([0.03, 0.02])
        xy = np.asarray(area.center) + jitter
        set_object_pose(env, str(obj), xy, handover.top_z + object_class(str(obj)).rest_height + 1e-4,
                    float(rng.uniform(-math.pi, math.pi)))  # fmt: skip
    assert env.sample is not None
    drawn = str(rng.choice(ROBOT_POSES))
    robot = robot or drawn
    if robot == "sterile":
        st = table_station(env.sample.tables[STERILE_TABLE], rng.uniform(0.2, 0.35), rng.uniform(-0.45, 0.45))
    elif robot == "handover":
        st = table_station(
            env.sample.tables[HANDOVER_TABLE], rng.uniform(0.2, 0.35), rng.uniform(-0.25, 0.25)
        )
    else:
        st = handover_staging(env.surgeon)
    set_base_pose(env.model, env.data, Station(st.x, st.y, st.yaw + rng.uniform(-0.15, 0.15)))
    pose = arm_pose(rng)
    apply_pose(env.model, env.data, pose if arms else dict.fromkeys(pose, 0.0))  # runs forward kinematics
    return robot


def object_center(env: WorkflowEnv, name: str) -> np.ndarray:
    """Centre (3,) m of the world-axis bounding box of ``name``'s geoms."""
    m, d = env.model, env.data
    _, geoms = env.object_ids(name)
    corners = []
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], float)
    for g in geoms:
        centre, half = m.geom_aabb[g][:3], m.geom_aabb[g][3:]
        local = centre + signs * half
        corners.append(local @ d.geom_xmat[g].reshape(3, 3).T + d.geom_xpos[g])
    pts = np.concatenate(corners)
    return (pts.min(axis=0) + pts.max(axis=0)) / 2.0


def ground_truth(env: WorkflowEnv, tables: tuple[TableTop, ...]) -> dict[str, TrueObject]:
    """Every object class's truth in ``env`` now (parked objects: no table)."""
    out = {}
    for name in OBJECT_CLASS_NAMES:
        centre = object_center(env, name)
        bottom = centre.copy()
        bottom[2] = float(env.data.xpos[env.object_ids(name)[0]][2]) - object_class(name).rest_height
        table = table_at(tables, bottom, tolerance_m=0.02)
        slot = (table.slot_of(centre[:2]) or "") if table is not None else ""
        out[name] = TrueObject(name, centre, table.name if table is not None else "", slot)
    return out


class BlobLabeller:
    """Names the object a blob shows from the segmentation renders of its frames (labels, scoring)."""

    def __init__(self, env: WorkflowEnv) -> None:
        m = env.model
        self._geom_object = np.full(m.ngeom + 1, -1, np.int64)  # index -1 (background) stays -1
        for k, name in enumerate(OBJECT_CLASS_NAMES):
            self._geom_object[env.object_ids(name)[1]] = k

    def label(self, blob: Blob, segmentations: list[np.ndarray]) -> str:
        """The object class shown by at least :data:`LABEL_SHARE` of ``blob``'s pixels, else background."""
        geoms = np.array([segmentations[f][r, c] for f, r, c in blob.source])
        objects = self._geom_object[geoms]
        counts = np.bincount(objects[objects >= 0], minlength=len(OBJECT_CLASS_NAMES))
        best = int(counts.argmax())
        return OBJECT_CLASS_NAMES[best] if counts[best] >= LABEL_SHARE * len(objects) else BACKGROUND

    def visible_pixels(self, segmentations: list[np.ndarray]) -> dict[str, int]:
        """Pixels of each object class over all ``segmentations``."""
        total = np.zeros(len(OBJECT_CLASS_NAMES), np.int64)
        for seg in segmentations:
            ids = self._geom_object[seg.ravel()]
            total += np.bincount(ids[ids >= 0], minlength=len(OBJECT_CLASS_NAMES))
        return dict(zip(OBJECT_CLASS_NAMES, (int(v) for v in total), strict=True))


@dataclass(frozen=True)
class SceneRender:
    """One scene's frames (what the inventory reads) and segmentations (labels, scoring only)."""

    frames: list[RgbdFrame]
    segmentations: list[np.ndarray]


def render_scene(env: WorkflowEnv, renderer: RgbdRenderer, cameras: tuple[str, ...]) -> SceneRender:
    """The RGB-D frames and segmentation renders of ``cameras`` in ``env``'s current state."""
    frames = [renderer.frame(env.data, c) for c in cameras]
    return SceneRender(frames, [renderer.segmentation(env.data, c) for c in cameras])
