"""Environment API: spaces, seeding, gymnasium's checker, registration and the LeRobot config."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from roboassist_vla.envs import TASKS, gym_id
from roboassist_vla.envs.configs import RoboAssistEnvConfig
from roboassist_vla.envs.layout import ActionLayout
from roboassist_vla.envs.tasks import GraspEnv
from roboassist_vla.envs.workflow import WorkflowEnv
from roboassist_vla.sim.exceptions import ConfigError

SMALL = {"observation_width": 24, "observation_height": 24}


@pytest.fixture(scope="module")
def pixel_env():
    env = GraspEnv(object_class="syringe", **SMALL)
    yield env
    env.close()


def _rollout(env, seed, n=4):
    obs, _ = env.reset(seed=seed)
    frames = [obs]
    action = np.concatenate([obs["agent_pos"][:7] + 0.05, np.full(6, 0.3)]).astype(np.float32)
    for _ in range(n):
        obs, *_ = env.step(action)
        frames.append(obs)
    return frames


def test_observation_and_action_shapes(pixel_env):
    obs, info = pixel_env.reset(seed=0)
    assert set(obs["pixels"]) == {"global", "head", "wrist"}
    for image in obs["pixels"].values():
        assert image.shape == (24, 24, 3) and image.dtype == np.uint8
        assert image.std() > 1.0
    assert obs["agent_pos"].shape == (13,) and obs["agent_pos"].dtype == np.float32
    assert pixel_env.action_space.shape == (13,)
    assert pixel_env.observation_space.contains(obs)
    for key in ("is_success", "object_poses", "surgeon_contact_force", "d_t", "d_min"):
        assert key in info
    assert info["object_poses"]["syringe"].shape == (7,)
    assert pixel_env.render().shape == (240, 320, 3)


def test_same_seed_same_observation_bytes_different_seed_different_layout(pixel_env):
    first, second = _rollout(pixel_env, 11), _rollout(pixel_env, 11)
    for a, b in zip(first, second, strict=True):
        assert a["agent_pos"].tobytes() == b["agent_pos"].tobytes()
        for cam in a["pixels"]:
            assert a["pixels"][cam].tobytes() == b["pixels"][cam].tobytes()
    layout_11 = pixel_env.sample.objects
    pixel_env.reset(seed=12)
    assert pixel_env.sample.objects["syringe"].pos != layout_11["syringe"].pos


def test_arm_tracks_its_joint_targets(grasp_env):
    obs, _ = grasp_env.reset(seed=0)
    target = obs["agent_pos"].copy()
    target[3] += 0.3  # elbow
    target[7:] = 0.8  # close the hand part-way
    for _ in range(30):  # 1 s
        obs, *_ = grasp_env.step(target)
    np.testing.assert_allclose(obs["agent_pos"][:7], target[:7], atol=0.03)
    assert np.all(obs["agent_pos"][9:] > 0.5)


def test_gymnasium_env_checker_passes():
    env = GraspEnv(object_class="gauze", **SMALL)
    try:
        check_env(env, skip_render_check=False)
    finally:
        env.close()


def test_every_task_is_registered_and_one_builds_through_gym_make():
    for task in TASKS:
        assert gym_id(task) in gym.registry
    assert len([t for t in TASKS if t.startswith("grasp_")]) == 7
    env = gym.make(gym_id("place"), obs_type="state")
    obs, _ = env.reset(seed=0)
    assert obs["agent_pos"].shape == (13,)
    assert env.spec.max_episode_steps == 240
    env.close()


def test_workflow_env_kinematic_base_moves_and_runs_the_surgeon():
    env = WorkflowEnv(obs_type="state", base="kinematic")
    try:
        obs, info = env.reset(seed=0)
        assert obs["agent_pos"].shape == (16,) and env.action_space.shape == (16,)
        start = obs["agent_pos"][-3:].copy()
        action = np.concatenate([obs["agent_pos"][:13], [0.5, 0.0, 0.0]]).astype(np.float32)
        for _ in range(30):
            obs, reward, terminated, _, info = env.step(action)
        moved = obs["agent_pos"][-3:] - start
        assert np.linalg.norm(moved[:2]) == pytest.approx(0.5, abs=0.02)  # 0.5 m/s for 1 s
        assert not terminated and reward == 0.0
        assert info["surgeon_phase"] == "working" and info["d_t"] > 0
    finally:
        env.close()


def test_bad_env_settings_are_one_line_errors_naming_the_field():
    with pytest.raises(ConfigError, match=r"env\.object_class='scalpel'"):
        GraspEnv(object_class="scalpel")
    with pytest.raises(ConfigError, match=r"env\.cameras='chest'"):
        GraspEnv(cameras=("global", "chest"))
    with pytest.raises(ConfigError, match=r"env\.arms"):
        ActionLayout("middle")  # type: ignore[arg-type]
    with pytest.raises(ConfigError, match=r"env\.task"):
        RoboAssistEnvConfig(task="juggle")


def test_lerobot_config_features_match_the_env_and_the_factory_builds_it():
    from lerobot.envs.factory import make_env, make_env_config
    from lerobot.envs.utils import env_to_policy_features, preprocess_observation

    cfg = make_env_config("roboassist", task="grasp_syringe", **SMALL)
    assert cfg.type == "roboassist" and cfg.gym_id == "gym_roboassist/grasp_syringe"
    features = env_to_policy_features(cfg)
    assert features["observation.state"].shape == (13,)
    assert features["action"].shape == (13,)
    for cam in ("global", "head", "wrist"):
        assert features[f"observation.images.{cam}"].shape == (3, 24, 24)
    vec = make_env(cfg, n_envs=1)["roboassist"][0]
    try:
        obs, _ = vec.reset(seed=[0])
        batch = preprocess_observation(obs)
        for key, feature in features.items():
            if key != "action":
                assert tuple(batch[key].shape[1:]) == feature.shape, key
        assert vec.call("task_description")[0].startswith("Pick up the syringe")
        assert vec.single_action_space.shape == features["action"].shape
    finally:
        vec.close()


def test_workflow_config_adds_the_base_to_action_and_state():
    cfg = RoboAssistEnvConfig(task="workflow", obs_type="state", arms="both")
    assert cfg.features["action"].shape == (29,) and cfg.features["agent_pos"].shape == (29,)


def test_configs_default_to_the_tasks_own_arms():
    """A two-hand grasp task gets both arms unless told otherwise; every other task the right arm."""
    from roboassist_vla.robots.sim_g1.configuration_sim_g1 import SimG1Config

    assert RoboAssistEnvConfig(task="grasp_aluminum_box", obs_type="state").features["action"].shape == (26,)
    assert RoboAssistEnvConfig(task="grasp_bottle", obs_type="state").features["action"].shape == (13,)
    assert RoboAssistEnvConfig(task="place", obs_type="state", arms="left").arms == "left"
    assert SimG1Config(task="grasp_aluminum_box").layout.action_dim == 26
    assert SimG1Config(task="handover").layout.action_dim == 13


def test_lerobot_plugin_discovery_registers_the_config():
    """What ``--env.discover_packages_path=roboassist_vla.envs`` makes lerobot's CLIs do."""
    from lerobot.configs.parser import load_plugin
    from lerobot.envs.configs import EnvConfig

    load_plugin("roboassist_vla.envs")
    assert EnvConfig.get_choice_class("roboassist") is RoboAssistEnvConfig


@pytest.mark.parametrize("name", ["bottle", "surgical_instrument"])
def test_grasp_target_spawns_within_the_right_hands_reach(name):
    env = GraspEnv(object_class=name, obs_type="state")
    try:
        for seed in (0, 1):
            env.reset(seed=seed)
            offset = env.data.body(name).xpos[:2] - env.base_pose()[:2]
            yaw = env.base_pose()[2]
            forward = offset @ [np.cos(yaw), np.sin(yaw)]
            lateral = offset @ [-np.sin(yaw), np.cos(yaw)]
            assert 0.25 < forward < 0.5 and -0.25 < lateral < 0.0, (forward, lateral)
    finally:
        env.close()


def test_both_arms_layout_drives_both_arms():
    env = GraspEnv(object_class="gauze", arms="both", obs_type="state")
    try:
        obs, _ = env.reset(seed=0)
        assert env.action_space.shape == (26,) and obs["agent_pos"].shape == (26,)
        names = env.layout.action_names()
        assert names[0] == "left_shoulder_pitch_joint" and names[13] == "right_shoulder_pitch_joint"
        target = obs["agent_pos"].copy()
        target[[3, 16]] += 0.3  # both elbows
        for _ in range(20):
            obs, *_ = env.step(target)
        np.testing.assert_allclose(obs["agent_pos"][[3, 16]], target[[3, 16]], atol=0.03)
    finally:
        env.close()


def test_two_hand_target_spawns_centred_between_the_hands():
    env = GraspEnv(object_class="aluminum_box", obs_type="state")
    try:
        assert env.layout.arms == "both"
        for seed in (0, 1):
            env.reset(seed=seed)
            offset = env.data.body("aluminum_box").xpos[:2] - env.base_pose()[:2]
            yaw = env.base_pose()[2]
            forward = offset @ [np.cos(yaw), np.sin(yaw)]
            lateral = offset @ [-np.sin(yaw), np.cos(yaw)]
            assert 0.3 < forward < 0.4 and abs(lateral) < 0.06, (forward, lateral)
    finally:
        env.close()
