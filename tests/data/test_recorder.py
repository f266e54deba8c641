"""The recorder writes real LeRobot v3 datasets and survives a real kill -9 mid-episode."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from lerobot.datasets.lerobot_dataset import LeRobotDataset

from roboassist_vla.data.episode_log import EpisodeInfo, read_episode_infos
from roboassist_vla.data.exceptions import DatasetExistsError, FeatureMismatchError, InvalidFeatureError
from roboassist_vla.data.features import dataset_features
from roboassist_vla.data.recorder import DatasetRecorder

SCRIPT = Path(__file__).with_name("record_stage_episodes.py")


def _record(root: Path, *args: str) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, str(SCRIPT), str(root), *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def _load(root: Path) -> LeRobotDataset:
    return LeRobotDataset("roboassist/test", root=root)


def test_kill_mid_episode_keeps_earlier_episodes_and_resume_appends(tmp_path):
    root = tmp_path / "ds"
    proc = _record(root, "5", "8", "--slow-after", "2")
    saved = []
    for line in proc.stdout:
        saved.append(line.strip())
        if len(saved) == 2:
            break
    # Episode 2 is now being recorded (slowly); kill the recorder without any chance to clean up.
    time.sleep(0.6)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=30)
    assert saved == ["saved 0", "saved 1"]

    ds = _load(root)
    assert ds.num_episodes == 2 and ds.num_frames == 16
    item = ds[15]
    assert item["observation.images.head"].shape == (3, 32, 32)
    assert int(item["episode_index"]) == 1
    infos = read_episode_infos(root, ds.num_episodes)
    assert [i["seed"] for i in infos] == [0, 1] and all(i["success"] for i in infos)

    # Resume appends after the saved episodes; the killed episode's frames are gone.
    resumed = _record(root, "1", "8", "--resume")
    out, err = resumed.communicate(timeout=120)
    assert resumed.returncode == 0, err
    assert out.strip() == "saved 2"
    ds = _load(root)
    assert ds.num_episodes == 3 and ds.num_frames == 24
    assert not list(root.glob("images/**/*.png"))  # no temporary frames left behind
    # Frames decode back to what was recorded: the state ramps up within each episode.
    states = np.stack([ds[i]["observation.state"].numpy() for i in range(16, 24)])
    assert np.all(np.diff(np.abs(states).sum(axis=1)) >= -1e-6)


def _features(cameras=("head",)):
    return dataset_features(["a", "b"], ["a", "b"], list(cameras), 32, 32)


def _frame(value: float) -> dict:
    return {
        "observation.state": np.full(2, value, np.float32),
        "action": np.zeros(2, np.float32),
        "observation.images.head": np.full((32, 32, 3), int(value * 10) % 255, np.uint8),
    }


def test_an_exception_mid_episode_keeps_saved_episodes(tmp_path):
    root = tmp_path / "ds"
    with (
        pytest.raises(RuntimeError, match="controller fell over"),
        DatasetRecorder("roboassist/test", root, 10, _features()) as rec,
    ):
        for _ in range(3):
            rec.add_frame(_frame(1.0), task="hold")
        rec.save_episode(EpisodeInfo(seed=0, source="teleop", success=True))
        rec.add_frame(_frame(2.0), task="hold")
        raise RuntimeError("controller fell over")
    ds = _load(root)
    assert ds.num_episodes == 1 and ds.num_frames == 3


def test_existing_dataset_is_not_overwritten(tmp_path):
    root = tmp_path / "ds"
    with DatasetRecorder("roboassist/test", root, 10, _features()) as rec:
        rec.add_frame(_frame(1.0), task="hold")
        rec.save_episode(EpisodeInfo(seed=0, source="scripted", success=True))
    with pytest.raises(DatasetExistsError, match="--resume=true"):
        DatasetRecorder("roboassist/test", root, 10, _features())


@pytest.mark.parametrize(
    "features,named",
    [
        (dataset_features(["a", "b", "c"], ["a", "b"], ["head"], 32, 32), "observation.state.shape"),
        (dataset_features(["a", "x"], ["a", "b"], ["head"], 32, 32), "observation.state.names"),
        (dataset_features(["a", "b"], ["a", "b"], ["head", "global"], 32, 32), "observation.images.global"),
        (dataset_features(["a", "b"], ["a", "b"], [], 32, 32), "observation.images.head"),
        (dataset_features(["a", "b"], ["a", "b"], ["head"], 32, 48), "observation.images.head.shape"),
    ],
)
def test_resuming_with_other_features_is_refused_naming_the_feature(tmp_path, features, named):
    root = tmp_path / "ds"
    with DatasetRecorder("roboassist/test", root, 10, _features()) as rec:
        rec.add_frame(_frame(1.0), task="hold")
        rec.save_episode(EpisodeInfo(seed=0, source="scripted", success=True))
    with pytest.raises(FeatureMismatchError) as err:
        DatasetRecorder("roboassist/test", root, 10, features, resume=True)
    message = str(err.value)
    assert named in message and "\n" not in message
    assert _load(root).num_episodes == 1  # nothing lost


def test_discarded_episode_leaves_no_trace(tmp_path):
    root = tmp_path / "ds"
    with DatasetRecorder("roboassist/test", root, 10, _features()) as rec:
        rec.add_frame(_frame(1.0), task="hold")
        rec.discard_episode()
        rec.add_frame(_frame(3.0), task="hold")
        rec.add_frame(_frame(3.0), task="hold")
        assert rec.save_episode(EpisodeInfo(seed=4, source="scripted", success=True)) == 0
    ds = _load(root)
    assert ds.num_episodes == 1 and ds.num_frames == 2
    assert float(ds[0]["observation.state"][0]) == 3.0


def test_too_small_video_frames_are_refused_before_the_encoder_crashes():
    with pytest.raises(InvalidFeatureError, match=r"observation.images.head=\(24, 16, 3\)"):
        dataset_features(["a"], ["a"], ["head"], 24, 16)
    assert (
        dataset_features(["a"], ["a"], ["head"], 24, 16, use_videos=False)["observation.images.head"]["dtype"]
        == "image"
    )
