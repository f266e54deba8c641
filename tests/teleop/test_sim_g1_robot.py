"""The simulated G1 satisfies LeRobot's Robot contract, builds through LeRobot's factories, and
records the same features as our scripted datasets; a recorded joint-target action replays exactly."""

import numpy as np
import pytest
from lerobot.datasets import aggregate_pipeline_dataset_features, create_initial_features
from lerobot.processor import make_default_processors
from lerobot.robots.utils import make_robot_from_config
from lerobot.teleoperators.utils import make_teleoperator_from_config
from lerobot.utils.errors import DeviceNotConnectedError
from lerobot.utils.feature_utils import combine_feature_dicts

from roboassist_vla.data.features import dataset_features, feature_mismatch
from roboassist_vla.envs.layout import ActionLayout
from roboassist_vla.robots import SimG1, SimG1Config
from roboassist_vla.robots.exceptions import RobotConfigError
from roboassist_vla.teleoperators import EECommand
from roboassist_vla.teleoperators.exceptions import TeleopDeviceError
from roboassist_vla.teleoperators.gamepad_ee import GamepadEETeleop, GamepadEETeleopConfig, gamepad_command
from roboassist_vla.teleoperators.keyboard_ee import KeyboardEETeleop, KeyboardEETeleopConfig


def test_features_match_what_get_observation_and_send_action_use(new_robot):
    robot = new_robot(camera_names="global,wrist", width=32, height=24)
    assert not robot.is_connected
    features = robot.observation_features  # callable before connect
    robot.connect()
    try:
        obs = robot.get_observation()
        assert list(obs) == list(features)
        for key, spec in features.items():
            if spec is float:
                assert isinstance(obs[key], float), key
            else:
                assert obs[key].shape == spec == (24, 32, 3) and obs[key].dtype == np.uint8, key
        applied = robot.send_action({name: 0.0 for name in robot.action_features})
        assert list(applied) == list(robot.action_features)
        assert all(isinstance(v, float) for v in applied.values())
        assert robot.is_calibrated and len(robot.cameras) == 2
    finally:
        robot.disconnect()
    with pytest.raises(DeviceNotConnectedError):
        robot.get_observation()


def test_factories_build_our_devices(tmp_path):
    robot = make_robot_from_config(SimG1Config(camera_names="", calibration_dir=tmp_path))
    assert isinstance(robot, SimG1) and robot.name == "roboassist_sim_g1"
    keyboard = make_teleoperator_from_config(KeyboardEETeleopConfig(source="queue", calibration_dir=tmp_path))
    assert isinstance(keyboard, KeyboardEETeleop)
    gamepad = make_teleoperator_from_config(GamepadEETeleopConfig(calibration_dir=tmp_path))
    assert isinstance(gamepad, GamepadEETeleop)


def test_lerobot_dataset_features_equal_our_scripted_dataset_features(new_robot):
    robot = new_robot(camera_names="global,head,wrist", width=96, height=96)
    teleop_processor, _, observation_processor = make_default_processors()
    lerobot_features = combine_feature_dicts(  # as lerobot-record builds its dataset's features
        aggregate_pipeline_dataset_features(
            teleop_processor, create_initial_features(action=robot.action_features), use_videos=True
        ),
        aggregate_pipeline_dataset_features(
            observation_processor,
            create_initial_features(observation=robot.observation_features),
            use_videos=True,
        ),
    )
    layout = ActionLayout("right")
    ours = dataset_features(
        layout.state_features(), layout.action_features(), ("global", "head", "wrist"), 96, 96
    )
    assert feature_mismatch(ours, lerobot_features) is None


def test_workflow_robot_has_base_command_and_pose(new_robot):
    robot = new_robot(task="workflow")
    assert list(robot.action_features)[-3:] == ["base_vx.vel", "base_vy.vel", "base_wz.vel"]
    assert list(robot.observation_features)[-3:] == ["base_x.pos", "base_y.pos", "base_yaw.pos"]
    robot.connect()
    try:
        start = robot.get_observation()
        for _ in range(15):
            applied = robot.send_action(EECommand(base=(0.3, 0.0, 0.0)).to_action())
        end = robot.get_observation()
        assert applied["base_vx.vel"] == pytest.approx(0.3)
        moved = np.hypot(end["base_x.pos"] - start["base_x.pos"], end["base_y.pos"] - start["base_y.pos"])
        assert moved == pytest.approx(15 * 0.3 * robot.env.control_dt, rel=1e-3)  # kinematic base
    finally:
        robot.disconnect()


def test_recorded_joint_targets_replay_to_the_same_states(new_robot):
    """What the teleop loop records (joint targets) reproduces the episode on a fresh robot."""
    robot = new_robot()
    robot.connect()
    states, actions = [], []
    for step in range(30):
        states.append(robot.get_observation())
        command = EECommand(linear=(0.1, 0.0, 0.05), hand_closure=min(1.0, step / 20))
        actions.append(robot.send_action(robot.joint_action(command)))
    robot.disconnect()
    replay = new_robot()
    replay.connect()
    for state, action in zip(states, actions, strict=True):
        assert replay.get_observation() == pytest.approx(state, abs=1e-6)
        assert replay.send_action(action) == action
    replay.disconnect()
    assert states[-1]["right_shoulder_pitch_joint.pos"] < states[0]["right_shoulder_pitch_joint.pos"] - 0.05


def test_missing_joint_key_is_named(robot):
    action = {name: 0.0 for name in robot.action_features}
    del action["right_elbow_joint.pos"]
    with pytest.raises(RobotConfigError, match=r"^action\[.right_elbow_joint.pos.\]="):
        robot.send_action(action)


@pytest.mark.parametrize(
    ("changes", "field"),
    [
        ({"task": "juggle"}, "robot.task"),
        ({"camera_names": "global,belly"}, "robot.camera_names"),
        ({"arms": "three"}, "robot.arms"),
        ({"fps": 0}, "robot.fps"),
        ({"hand_preset": "open"}, "robot.hand_preset"),
        ({"workflow_base": "flying"}, "robot.workflow_base"),
    ],
)
def test_bad_robot_config_names_the_field(changes, field):
    with pytest.raises(RobotConfigError, match=rf"^{field}="):
        SimG1Config(**changes)


def test_gamepad_without_pygame_fails_at_connect_in_one_line(tmp_path):
    try:
        import pygame  # noqa: F401
    except ImportError:
        pass
    else:
        pytest.skip("pygame is installed here")
    pad = GamepadEETeleop(GamepadEETeleopConfig(calibration_dir=tmp_path))
    with pytest.raises(TeleopDeviceError, match="needs pygame") as error:
        pad.connect()
    assert "\n" not in str(error.value)


def test_gamepad_mapping_signs():
    cfg = GamepadEETeleopConfig(linear_speed=0.1, deadzone=0.1)
    # Left stick pushed up (pygame: negative y), right trigger half pulled, d-pad up.
    axes = [0.05, -1.0, -1.0, 0.0, 0.5, 0.0]
    command = gamepad_command(axes, [False] * 6, (0, 1), cfg)
    assert command.linear == pytest.approx((0.1, 0.0, -0.05))  # forward; x-stick inside the deadzone
    assert command.hand_closure == pytest.approx(0.5)
    assert command.base[0] == pytest.approx(cfg.base_speed)


def test_ee_commands_continue_from_joint_targets_sent_before(robot):
    """After a replay/policy moved the arm with joint targets, a zero end-effector command holds the
    arm where those targets put it (no jump back to an old goal), and a small command moves a little."""
    action = {n: float(v) for n, v in zip(robot.action_features, robot.holding_action(), strict=True)}
    action["right_elbow_joint.pos"] += 0.3
    for _ in range(20):
        robot.send_action(action)
    held = robot.send_action(EECommand().to_action())
    assert held["right_elbow_joint.pos"] == pytest.approx(action["right_elbow_joint.pos"])
    moved = robot.send_action(EECommand(linear=(0.0, 0.0, 0.1)).to_action())
    assert 0.0 < abs(moved["right_elbow_joint.pos"] - action["right_elbow_joint.pos"]) < 0.05
