"""The two-hand grasp of the aluminium box: GraspEnv's two-arm layout, spawn and predicate, the scripted
BimanualGraspExpert in real physics, and a recording of its 26-number actions (state-only envs except
the one 32 px recording)."""

import math

import numpy as np
import pytest
from lerobot.datasets.lerobot_dataset import LeRobotDataset

from roboassist_vla.data.collection import RecordConfig, record, repo_id, skill_features
from roboassist_vla.data.experts.bimanual_grasp import BimanualGraspExpert, handle_axis
from roboassist_vla.data.experts.grasp_experts import grasp_expert
from roboassist_vla.data.experts.grasp_frames import in_robot_frame
from roboassist_vla.envs.layout import ActionLayout
from roboassist_vla.envs.predicates import grasp_check
from roboassist_vla.envs.registration import EPISODE_STEPS
from roboassist_vla.envs.tasks import BIMANUAL_CLEAR_RADIUS, GraspEnv
from roboassist_vla.sim.exceptions import ConfigError
from roboassist_vla.sim.scene.objects import footprint_half_extents, object_class
from roboassist_vla.sim.scene.tables import STERILE_TABLE

BOX = "aluminum_box"
# Seeds 8 and 30: successes of the 50-seed benchmark (bench/experts.py) that succeed earliest (steps
# 87 and 91 of 240), so the test's episodes stay short; both hold the box >= 12 cm up after the lift.
GOOD_SEEDS = (8, 30)


@pytest.fixture(scope="module")
def env():
    env = GraspEnv(BOX, obs_type="state")
    yield env
    env.close()


def test_the_box_task_drives_both_arms_and_refuses_one(env):
    assert object_class(BOX).hands == 2
    assert env.layout.arms == "both" and env.action_space.shape == (26,)
    with pytest.raises(ConfigError, match=r"env\.arms"):
        GraspEnv(BOX, arms="right", obs_type="state")


def test_the_box_spawns_squared_between_the_hands_with_room_for_them(env):
    squared = object_class(BOX).squared_yaw
    for seed in range(6):
        _, info = env.reset(seed=seed)
        obj = in_robot_frame(env.data, info["object_poses"][BOX])
        x, y, _ = obj.translation()
        _, turn = handle_axis(obj)
        # The robot docks at the table as it lies, so the table's jitter does not move the box away.
        assert 0.335 < x < 0.365 and abs(y) < 0.035, (seed, x, y)
        assert abs(turn) <= squared + 1e-6, (seed, turn)
        centre = np.asarray(env.sample.objects[BOX].pos[:2])
        # Its footprint box (not only its centre) lies inside the table top, the edge margin kept.
        table = env.sample.tables[STERILE_TABLE]
        hx, hy = footprint_half_extents(object_class(BOX))
        yaw = env.sample.objects[BOX].yaw
        rot = np.array([[math.cos(yaw), -math.sin(yaw)], [math.sin(yaw), math.cos(yaw)]])
        for corner in ((hx, hy), (hx, -hy), (-hx, hy), (-hx, -hy)):
            local = table.rotation().T @ (centre + rot @ corner - np.asarray(table.center))
            assert np.all(np.abs(local) <= table.half_extents - 0.03 + 1e-6), (seed, local)
        for name, pose in env.sample.objects.items():
            if name != BOX:
                gap = np.linalg.norm(np.asarray(pose.pos[:2]) - centre)
                assert gap >= BIMANUAL_CLEAR_RADIUS + object_class(name).footprint_radius - 1e-9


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
    assert features["action"]["names"] == list(ActionLayout("both").action_names())
    summary = record(cfg)
    assert summary.saved == 1, summary.line()
    rid = repo_id("grasp", BOX)
    dataset = LeRobotDataset(rid, root=tmp_path / rid)
    frame = dataset[0]
    assert frame["action"].shape == (26,) and frame["observation.state"].shape == (26,)
    assert dataset.meta.features["action"]["names"] == list(ActionLayout("both").action_names())
    assert math.isclose(dataset.fps, 30)
