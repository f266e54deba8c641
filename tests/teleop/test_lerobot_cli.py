"""Stock lerobot CLIs on the simulated G1: ``lerobot-record`` (plugins through
``discover_packages_path``) writes a loadable dataset of joint targets whose replay reproduces the
recorded states, and ``lerobot-replay`` finds the plugins through the installed-distribution shim."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from lerobot.datasets import LeRobotDataset

from roboassist_vla.data.features import dataset_features, feature_mismatch
from roboassist_vla.envs.layout import ActionLayout

REPO = Path(__file__).resolve().parents[2]
BIN = Path(sys.executable).parent
REPO_ID = "roboassist/teleop_cli_test"
KEYS = "w:10,c:10"  # forward for 10 frames, then close the hand for 10
ROBOT_ARGS = ["--robot.type=roboassist_sim_g1", "--robot.task=grasp_bottle", "--robot.seed=3",
              "--robot.camera_names=wrist", "--robot.width=32", "--robot.height=32"]  # fmt: skip


def run_cli(args: list[str], env: dict[str, str] | None = None) -> None:
    full_env = {**os.environ, **(env or {})}
    result = subprocess.run(args, capture_output=True, text=True, timeout=240, env=full_env)
    assert result.returncode == 0, result.stderr[-3000:]


@pytest.fixture(scope="module")
def recorded(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("teleop") / "dataset"
    run_cli([
        str(BIN / "lerobot-record"),
        "--robot.discover_packages_path=roboassist_vla.robots",
        "--teleop.discover_packages_path=roboassist_vla.teleoperators",
        *ROBOT_ARGS, f"--robot.calibration_dir={root.parent / 'calib'}",
        "--teleop.type=roboassist_keyboard_ee", "--teleop.source=script", f"--teleop.key_script={KEYS}",
        f"--dataset.repo_id={REPO_ID}", f"--dataset.root={root}", "--dataset.single_task=pick up the bottle",
        "--dataset.num_episodes=1", "--dataset.episode_time_s=4", "--dataset.reset_time_s=0",
        "--dataset.push_to_hub=false", "--dataset.no_stamp=true", "--play_sounds=false",
    ])  # fmt: skip
    return root


def test_record_writes_our_layout_and_replays_exactly(recorded, new_robot):
    dataset = LeRobotDataset(REPO_ID, root=recorded)
    layout = ActionLayout("right")
    ours = dataset_features(layout.state_features(), layout.action_features(), ("wrist",), 32, 32)
    assert feature_mismatch(ours, dataset.features) is None
    assert dataset.num_episodes == 1 and dataset.fps == 30 and dataset.meta.robot_type == "roboassist_sim_g1"
    n = dataset.num_frames
    assert n >= 21, n  # the key script needs 20 frames; 4 s give more unless the machine crawls
    frames = [dataset[i] for i in range(n)]
    actions = np.stack([f["action"].numpy() for f in frames])
    states = np.stack([f["observation.state"].numpy() for f in frames])
    assert frames[0]["observation.images.wrist"].shape == (3, 32, 32)
    assert frames[0]["task"] == "pick up the bottle"
    # 'w' moved the arm (joint targets changed), 'c' then closed the fingers' servo targets.
    assert np.abs(actions[9, :7] - actions[0, :7]).max() > 0.05
    assert np.all(actions[:10, 7:] == 0.0) and np.all(actions[19, 9:] > 1.0)
    # The recorded action is what the robot applied: replaying it on a fresh robot with the same seed
    # reproduces every recorded state.
    robot = new_robot(seed=3)
    robot.connect()
    names = layout.action_features()
    for state, action in zip(states, actions, strict=True):
        replayed = np.array(list(robot.get_observation().values()), dtype=np.float32)
        np.testing.assert_allclose(replayed, state, atol=1e-5)
        robot.send_action(dict(zip(names, action.tolist(), strict=True)))
    robot.disconnect()


def test_replay_finds_the_plugin_through_the_shim_distribution(recorded, tmp_path):
    # What `pip install -e ./plugins/lerobot_robot_roboassist` leaves behind: a dist-info naming the
    # distribution (lerobot imports installed distributions named lerobot_robot_*), and the package.
    dist_info = tmp_path / "site" / "lerobot_robot_roboassist-0.1.0.dist-info"
    dist_info.mkdir(parents=True)
    metadata = "Metadata-Version: 2.1\nName: lerobot_robot_roboassist\nVersion: 0.1.0\n"
    (dist_info / "METADATA").write_text(metadata)
    path = os.pathsep.join([str(dist_info.parent), str(REPO / "plugins" / "lerobot_robot_roboassist")])
    run_cli([
        str(BIN / "lerobot-replay"), *ROBOT_ARGS, f"--robot.calibration_dir={tmp_path / 'calib'}",
        f"--dataset.repo_id={REPO_ID}", f"--dataset.root={recorded}", "--dataset.episode=0",
        "--play_sounds=false",
    ], env={"PYTHONPATH": path})  # fmt: skip
