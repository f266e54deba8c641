"""The camera table inventory and memory M_t on real MuJoCo renders of seeded scenes (the inventory's
default cameras and size).

The scene is the deployment's world (kinematic base) with every object class on the sterile table;
objects and the robot are moved kinematically between renders. Ground truth (MuJoCo's poses) is read
only to check the answers.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from roboassist_vla.control import Pose2D
from roboassist_vla.eval.inventory_scenes import (
    draw_scene,
    ground_truth,
    park_object,
    scene_env,
    set_object_pose,
)
from roboassist_vla.perception.table_inventory.blobs import find_blobs
from roboassist_vla.perception.table_inventory.camera_model import back_project, focal_px, project
from roboassist_vla.perception.table_inventory.config import InventoryConfig
from roboassist_vla.perception.table_inventory.exceptions import InventoryConfigError
from roboassist_vla.perception.table_inventory.inventory import Detection
from roboassist_vla.perception.table_inventory.memory import MISSING_AFTER, Availability, ObjectMemory
from roboassist_vla.perception.table_inventory.rgbd import RgbdFrame
from roboassist_vla.planner.vocabulary import HANDOVER_TABLE, STERILE_TABLE
from roboassist_vla.runtime.camera_perception import CameraPerception, table_map
from roboassist_vla.runtime.deployment_config import PERCEPTION, DeploymentConfig
from roboassist_vla.runtime.perception_sources import PERCEPTION_SOURCES
from roboassist_vla.sim.poses import ARMS_FORWARD, apply_pose
from roboassist_vla.sim.scene.objects import OBJECT_CLASS_NAMES, object_class
from roboassist_vla.sim.scene.operating_room import set_base_pose, table_station

SEED = 9  # a held-out scene in which the head camera sees all seven objects
POSITION_TOLERANCE_M = 0.04


@pytest.fixture(scope="module")
def scene():
    env = scene_env()
    perception = CameraPerception(env, Pose2D(0.0, 0.0, 0.0))
    yield env, perception
    perception.close()
    env.close()


def _face(env, table: str, distance: float = 0.3) -> None:
    assert env.sample is not None
    set_base_pose(env.model, env.data, table_station(env.sample.tables[table], distance))
    mujoco.mj_forward(env.model, env.data)


def test_every_object_class_on_its_table_is_found_with_its_class_and_place(scene):
    env, perception = scene
    draw_scene(env, SEED, robot="sterile", moved=0, arms=False)
    truth = ground_truth(env, table_map(env))
    found = {d.object_class: d for d in perception.observe()}
    assert set(found) == set(OBJECT_CLASS_NAMES)
    for name, det in found.items():
        assert det.table == truth[name].table == STERILE_TABLE
        error = float(np.linalg.norm(det.position - truth[name].center))
        assert error < POSITION_TOLERANCE_M, (name, error)


def test_memory_follows_a_moved_object_and_keeps_what_is_out_of_view(scene):
    env, perception = scene
    draw_scene(env, SEED, robot="sterile", moved=0, arms=False)
    perception.memory = ObjectMemory()
    perception.observe()
    assert all(perception.memory.site_of(o) == STERILE_TABLE for o in OBJECT_CLASS_NAMES)
    # The gauze is carried to slot 1 (kinematically) and the robot turns to the handover table.
    handover = {t.name: t for t in table_map(env)}[HANDOVER_TABLE]
    slot = handover.slots[1]
    set_object_pose(
        env, "gauze", np.asarray(slot.center), handover.top_z + object_class("gauze").rest_height, 0.3
    )
    _face(env, HANDOVER_TABLE)
    perception.observe()
    world = perception.world(OBJECT_CLASS_NAMES)
    assert world.site_of("gauze") == slot.name
    # Out of view, the others keep the place they were last seen in.
    assert all(world.site_of(o) == STERILE_TABLE for o in OBJECT_CLASS_NAMES if o != "gauze")
    # Back at the sterile table with the bottle gone: missing after MISSING_AFTER clear views of its place.
    park_object(env, "bottle")
    _face(env, STERILE_TABLE)
    entry = perception.memory.entries["bottle"]
    for _ in range(MISSING_AFTER):
        perception.observe()
    assert perception.memory.availability("bottle") is Availability.MISSING, (entry, perception.detections)
    assert perception.world(OBJECT_CLASS_NAMES).site_of("bottle") is None
    assert perception.memory.site_of("gauze") == slot.name  # its slot is out of view: remembered


def test_the_robots_hand_over_the_table_is_not_an_object(scene):
    env, perception = scene
    draw_scene(env, SEED, robot="sterile", moved=0, arms=False)
    for name in OBJECT_CLASS_NAMES:
        park_object(env, name)
    _face(env, STERILE_TABLE, distance=0.15)
    # Both hands reach over the top, palms ~7 cm above it (fingers near the table: the hard case).
    reach = {
        f"{s}_{j}_joint": v for s in ("left", "right") for j, v in (("shoulder_pitch", -0.7), ("elbow", 1.0))
    }
    apply_pose(env.model, env.data, {**ARMS_FORWARD, **reach})
    sterile = {t.name: t for t in table_map(env)}[STERILE_TABLE]
    palms = [env.data.xpos[env.model.body(f"{s}_hand_palm").id] for s in ("left", "right")]
    assert all(sterile.contains(p[None, :2])[0] and 0.0 < p[2] - sterile.top_z < 0.3 for p in palms), palms
    detections = perception.observe()
    # Without the self-filter the hands are blobs over the table; with it, nothing is detected.
    unfiltered = find_blobs(perception.frames, (sterile,))
    assert any(min(np.linalg.norm(b.centroid - p) for p in palms) < 0.12 for b in unfiltered)
    assert detections == []


def test_an_unknown_camera_is_a_one_line_value_error_naming_it(scene):
    env, _ = scene
    with pytest.raises(ValueError, match="ceiling") as err:
        CameraPerception(env, Pose2D(0.0, 0.0, 0.0), InventoryConfig(cameras=("head", "ceiling")))
    assert isinstance(err.value, InventoryConfigError) and "\n" not in str(err.value)
    with pytest.raises(ValueError, match="min_confidence"):
        InventoryConfig(min_confidence=2.0)


def test_camera_perception_is_the_deployment_default_and_privileged_the_ablation():
    assert set(PERCEPTION) == set(PERCEPTION_SOURCES) >= {"privileged", "camera"}
    assert DeploymentConfig().perception == "camera"
    assert DeploymentConfig(perception="privileged").perception == "privileged"


# --------------------------------------------------------------------- memory rules (no rendering)
def _seen(obj: str, site: str, xy: tuple[float, float] = (0.0, 0.0), conf: float = 0.9) -> Detection:
    table = site.split("/")[0]
    return Detection(obj, table, site if "/" in site else None, np.array([*xy, 0.8]), conf, 100)


def test_memory_applies_grasp_release_and_delivery_and_ignores_sightings_of_held_or_delivered():
    memory = ObjectMemory()
    memory.observe(0.0, [_seen("syringe", STERILE_TABLE)])
    assert memory.site_of("syringe") == STERILE_TABLE
    memory.grasped("syringe", 1.0)
    memory.observe(1.5, [_seen("syringe", STERILE_TABLE)])  # a held object over a table is in the hand
    assert memory.availability("syringe") is Availability.HELD and memory.site_of("syringe") is None
    memory.released("syringe", 2.0, "handover_table/slot_2", np.array([1.0, 0.0, 0.8]))
    assert memory.site_of("syringe") == "handover_table/slot_2"
    # Seen elsewhere: the camera wins over where the hand let go.
    memory.observe(3.0, [_seen("syringe", "handover_table/slot_1", conf=0.6)])
    assert memory.site_of("syringe") == "handover_table/slot_1"
    memory.grasped("syringe", 4.0)
    memory.released("syringe", 5.0, None, None)  # let go over no table: place unknown
    assert memory.availability("syringe") is Availability.MISSING
    memory.delivered("gauze", 6.0)
    memory.observe(7.0, [_seen("gauze", STERILE_TABLE)])
    assert memory.availability("gauze") is Availability.DELIVERED


def test_memory_keeps_places_out_of_view_and_forgets_only_after_clear_views():
    memory = ObjectMemory(missing_after=2)
    memory.observe(0.0, [_seen("bottle", STERILE_TABLE)])
    for t in range(5):
        memory.observe(1.0 + t, [], in_view=lambda p: False)
    assert memory.site_of("bottle") == STERILE_TABLE
    memory.observe(10.0, [], in_view=lambda p: True)
    assert memory.site_of("bottle") == STERILE_TABLE
    memory.observe(11.0, [], in_view=lambda p: True)
    assert memory.availability("bottle") is Availability.MISSING
    assert math.isclose(memory.entries["bottle"].since, 11.0)


# ------------------------------------------------------------------ camera model (no rendering)
def test_projecting_then_back_projecting_a_point_returns_it_within_a_pixel():
    rng = np.random.default_rng(0)
    yaw, pitch = 0.4, -0.7  # looking down and to the side
    rz = np.array([[math.cos(yaw), -math.sin(yaw), 0], [math.sin(yaw), math.cos(yaw), 0], [0, 0, 1]])
    rx = np.array([[1, 0, 0], [0, math.cos(pitch), -math.sin(pitch)], [0, math.sin(pitch), math.cos(pitch)]])
    frame = RgbdFrame("head", np.zeros((240, 320, 3), np.uint8), np.zeros((240, 320), np.float32),
                      np.array([0.2, -0.1, 1.5]), rz @ rx, 65.0)  # fmt: skip
    pixel_m = 1.0 / focal_px(65.0, 240)  # per metre of depth
    for _ in range(50):
        u, v, d = rng.uniform(10, 310), rng.uniform(10, 230), rng.uniform(0.3, 3.0)
        cam = np.array([(u + 0.5 - 160) * d * pixel_m, -(v + 0.5 - 120) * d * pixel_m, -d])
        point = frame.mat @ cam + frame.pos
        cols, rows, depth = project(frame, point[None])
        assert abs(cols[0] - u) < 1e-6 and abs(rows[0] - v) < 1e-6 and abs(depth[0] - d) < 1e-9
        frame.depth[int(rows[0] + 0.5), int(cols[0] + 0.5)] = d
        back = back_project(frame, np.array([int(rows[0] + 0.5)]), np.array([int(cols[0] + 0.5)]))[0]
        assert np.linalg.norm(back - point) <= 0.75 * d * pixel_m + 1e-6
