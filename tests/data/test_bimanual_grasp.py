"""The two-hand grasps of the aluminium box and the surgical drape: GraspEnv's two-arm layout, spawn and
predicate, the scripted BimanualGraspExpert in real physics (palms under the box's handles, palms
squeezing the drape's end faces), and a recording of its 26-number actions (state-only envs except the
one 32 px recording)."""

import math

import numpy as np
import pytest
from lerobot.datasets.lerobot_dataset import LeRobotDataset

from roboassist_vla.control.robot_frame import in_robot_frame
from roboassist_vla.data.collection import RecordConfig, record, repo_id, skill_features
from roboassist_vla.data.experts.bimanual_grasp import BimanualGraspExpert
from roboassist_vla.data.experts.grasp_experts import grasp_expert
from roboassist_vla.envs.layout import ActionLayout
from roboassist_vla.envs.predicates import grasp_check
from roboassist_vla.envs.registration import EPISODE_STEPS
from roboassist_vla.envs.tasks import BIMANUAL_CLEAR_RADIUS, GraspEnv
from roboassist_vla.grasping.bimanual_styles import (
    BIMANUAL_STYLES,
    BimanualGraspStyle,
    bimanual_palm_poses,
    handle_axis,
)
from roboassist_vla.sim.exceptions import ConfigError
from roboassist_vla.sim.hands.base import palm_normal_sign
from roboassist_vla.sim.scene.objects import footprint_half_extents, object_class
from roboassist_vla.sim.scene.tables import STERILE_TABLE

BOX = "aluminum_box"
DRAPE = "surgical_drape"
# Seeds 8 and 30: successes of the 50-seed benchmark (bench/experts.py) that succeed earliest (steps
# 87 and 91 of 240), so the test's episodes stay short; both hold the box >= 12 cm up after the lift.
GOOD_SEEDS = (8, 30)


@pytest.fixture(scope="module")
def env():
    env = GraspEnv(BOX, obs_type="state")
    yield env
    env.close()


@pytest.fixture(scope="module")
def drape_env():
    env = GraspEnv(DRAPE, obs_type="state")
    yield env
    env.close()


def test_the_box_task_drives_both_arms_and_refuses_one(env):
    assert object_class(BOX).hands == 2
    assert env.layout.arms == "both" and env.action_space.shape == (26,)
    with pytest.raises(ConfigError, match=r"env\.arms"):
        GraspEnv(BOX, arms="right", obs_type="state")


@pytest.mark.parametrize("name", [BOX, DRAPE])
def test_two_hand_classes_spawn_squared_between_the_hands_with_room_for_them(env, drape_env, name):
    env = {BOX: env, DRAPE: drape_env}[name]
    squared = object_class(name).squared_yaw
    for seed in range(6):
        _, info = env.reset(seed=seed)
        obj = in_robot_frame(env.data, info["object_poses"][name])
        x, y, _ = obj.translation()
        _, turn = handle_axis(obj)
        # The robot docks at the table as it lies, so the table's jitter does not move the object away.
        assert 0.335 < x < 0.365 and abs(y) < 0.035, (seed, x, y)
        assert abs(turn) <= squared + 1e-6, (seed, turn)
        centre = np.asarray(env.sample.objects[name].pos[:2])
        # Its footprint box (not only its centre) lies inside the table top, the edge margin kept.
        table = env.sample.tables[STERILE_TABLE]
        hx, hy = footprint_half_extents(object_class(name))
        yaw = env.sample.objects[name].yaw
        rot = np.array([[math.cos(yaw), -math.sin(yaw)], [math.sin(yaw), math.cos(yaw)]])
        for corner in ((hx, hy), (hx, -hy), (-hx, hy), (-hx, -hy)):
            local = table.rotation().T @ (centre + rot @ corner - np.asarray(table.center))
            assert np.all(np.abs(local) <= table.half_extents - 0.03 + 1e-6), (seed, local)
        for other, pose in env.sample.objects.items():
            if other != name:
                gap = np.linalg.norm(np.asarray(pose.pos[:2]) - centre)
                assert gap >= BIMANUAL_CLEAR_RADIUS[name] + object_class(other).footprint_radius - 1e-9


def test_one_hand_classes_keep_counting_the_primary_hand_only():
    env = GraspEnv("gauze", arms="both", obs_type="state")
    try:
        np.testing.assert_array_equal(env._grasping_geoms, env.hand_geoms("right"))
    finally:
        env.close()


@pytest.mark.parametrize("seed", GOOD_SEEDS)
def test_seeded_two_hand_episodes_lift_the_box_on_both_hands(env, seed):
    expert = grasp_expert(env)
    assert isinstance(expert, BimanualGraspExpert)
    obs, info = env.reset(seed=seed)
    expert.reset(seed)
    body, geoms = env.object_ids(BOX)
    rest_z = env.sample.objects[BOX].pos[2] - 0.001
    first_success = None
    for step in range(EPISODE_STEPS["grasp"]):
        obs, _, success, _, info = env.step(expert.act(obs, info))
        if success and first_success is None:
            first_success = step
            # Both hands carry it: counting only the right hand's geoms, the left is an "other" contact.
            assert not grasp_check(env.data, body, geoms, env.hand_geoms("right"), rest_z).success
        if expert.phase == "hold":  # the full lift is done
            break
    assert first_success is not None and expert.phase == "hold", (first_success, expert.phase)
    assert info["is_success"] and info["check"]["lift"] >= 0.12, info["check"]


def test_the_drape_is_squeezed_between_palms_facing_its_end_faces(drape_env):
    assert object_class(DRAPE).hands == 2 and drape_env.layout.arms == "both"
    expert = grasp_expert(drape_env)
    assert isinstance(expert, BimanualGraspExpert) and expert.style.grip == "ends"
    style = BIMANUAL_STYLES[DRAPE]
    _, info = drape_env.reset(seed=0)
    obj = in_robot_frame(drape_env.data, info["object_poses"][DRAPE])
    toward_left, _ = handle_axis(obj)
    poses = bimanual_palm_poses(style, obj)
    for side, (point, palm) in poses.items():
        # The palm's surface (2 cm behind its site along the palm normal) faces the other palm,
        # horizontal, `clearance` outside the end face.
        normal = palm.apply(np.array([0.0, palm_normal_sign(side), 0.0]))
        inward = -toward_left if side == "left" else toward_left
        assert float(normal @ inward) > 0.99, (side, normal)
        surface = point - 0.02 * normal - obj.translation()
        assert abs(surface @ inward) == pytest.approx(style.end_face + style.clearance, abs=1e-9)
    squeezed = bimanual_palm_poses(style, obj, out=-style.squeeze)
    gap, squeezed_gap = (np.linalg.norm(p["left"][0] - p["right"][0]) for p in (poses, squeezed))
    assert squeezed_gap == pytest.approx(gap - 2 * style.squeeze)


def test_a_style_with_an_unknown_grip_is_refused():
    with pytest.raises(ValueError, match=r"style\.grip"):
        BimanualGraspStyle(grip="pinch")


# Seeds 18 and 40: successes of the 50-seed benchmark that succeed earliest (steps 124 and 130 of 240),
# so the episodes stay short.
# The test runs on past the bench's 5 cm: the whole 18 cm lift and a 3 s hold, then the drape must still
# be >= 12 cm up on both hands (all 50 benchmark seeds are: 14.7-15.7 cm). The check can fail: the first
# design (palms centred on the end faces, 15 cm lift) let the drape of seeds 0-19 sink to 11.0-11.9 cm.
DRAPE_SEEDS = (18, 40)
HOLD_STEPS = 90


@pytest.mark.parametrize("seed", DRAPE_SEEDS)
def test_seeded_two_hand_episodes_squeeze_the_drape_up_and_hold_it(drape_env, seed):
    env, expert = drape_env, grasp_expert(drape_env)
    obs, info = env.reset(seed=seed)
    expert.reset(seed)
    body, geoms = env.object_ids(DRAPE)
    rest_z = env.sample.objects[DRAPE].pos[2] - 0.001
    held_steps = 0
    for _ in range(EPISODE_STEPS["grasp"] + HOLD_STEPS):  # past the task's 240 steps: the hold
        obs, _, _, _, info = env.step(expert.act(obs, info))
        held_steps += expert.phase == "hold"
        if held_steps >= HOLD_STEPS:
            break
    assert held_steps >= HOLD_STEPS, expert.phase
    assert info["is_success"] and info["check"]["lift"] >= 0.12, info["check"]
    # Squeezed between both hands: counting only the right hand's geoms, the left is an "other" contact.
    assert not grasp_check(env.data, body, geoms, env.hand_geoms("right"), rest_z).success


def _trajectory(env, expert, seed, steps=50):
    obs, info = env.reset(seed=seed)
    expert.reset(seed)
    actions = []
    for _ in range(steps):
        action = expert.act(obs, info)
        assert env.action_space.contains(action)
        obs, _, _, _, info = env.step(action)
        actions.append(action)
    return np.array(actions)


def test_same_seed_gives_the_same_episode_and_seeds_differ(env):
    expert = BimanualGraspExpert(env)
    first, again = _trajectory(env, expert, 3), _trajectory(env, expert, 3)
    assert first.tobytes() == again.tobytes()
    assert not np.allclose(first, _trajectory(env, expert, 5))


def test_record_writes_a_26_number_dataset(tmp_path):
    cfg = RecordConfig(object=BOX, episodes=1, seed=GOOD_SEEDS[0], cameras=["head"], width=32, height=32,
                       root=tmp_path, progress=False)  # fmt: skip
    features = skill_features(cfg)
    assert features["action"]["names"] == list(ActionLayout("both").action_features())
    summary = record(cfg)
    assert summary.saved == 1, summary.line()
    rid = repo_id("grasp", BOX)
    dataset = LeRobotDataset(rid, root=tmp_path / rid)
    frame = dataset[0]
    assert frame["action"].shape == (26,) and frame["observation.state"].shape == (26,)
    assert dataset.meta.features["action"]["names"] == list(ActionLayout("both").action_features())
    assert math.isclose(dataset.fps, 30)
