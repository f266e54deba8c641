"""`roboassist record --source=teleop`: the keyboard teleoperator, driven headless by a key script,
records real episodes into a real LeRobotDataset (grasp of the bottle: success, save, discard & redo,
stop), which stock LeRobot loads back and whose actions replay to the recorded states."""

import draccus
import numpy as np
import pytest
from lerobot.datasets.lerobot_dataset import LeRobotDataset

from roboassist_vla.cli import main as cli_main
from roboassist_vla.data.collection import RecordConfig, record, skill_features
from roboassist_vla.data.episode_log import read_episode_infos
from roboassist_vla.data.features import feature_mismatch
from roboassist_vla.data.instructions import instruction
from roboassist_vla.teleoperators.episode_control import EpisodeSignal
from roboassist_vla.teleoperators.gamepad_ee import GamepadEETeleopConfig, gamepad_signal
from roboassist_vla.teleoperators.keyboard_ee import KeyboardEETeleop, KeyboardEETeleopConfig, QueueKeySource

from .replay import assert_replays_to_first_success

SEED = 2
# Seed 2's bottle from the start pose (keys at 0.1 m/s and 0.6 rad/s, 30 fps): level the palm (i),
# out to the right (d), down to grasp height (g), forward beside the bottle (w), slide onto it (a),
# close (c), lift (t): the grasp predicate holds during the lift and ends the episode (measured: step
# 176). Then seed 3: a little motion discarded (backspace), redone and saved early (enter); seed 4 is
# stopped (esc) after a few steps.
GRASP_KEYS = "i:26,d:25,g:41,w:18,a:30,c:12,_:5,t:30"
SCRIPT = f"{GRASP_KEYS},w:5,backspace:1,w:10,enter:1,w:3,esc:1"
CAMERAS = ["head"]


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    """(dataset folder, the run's summary) of one headless teleop run, configured by CLI flags."""
    tmp = tmp_path_factory.mktemp("teleop_record")
    args = ["--skill=grasp", "--object=bottle", "--source=teleop", f"--seed={SEED}", "--episodes=5",
            "--cameras=[head]", "--width=32", "--height=32", "--keep_failures=true", "--progress=false",
            f"--root={tmp}", "--teleop.type=keyboard_ee", f"--teleop.key_script={SCRIPT}",
            f"--teleop.calibration_dir={tmp / 'calib'}"]  # fmt: skip
    summary = record(draccus.parse(RecordConfig, args=args))
    return tmp / "roboassist" / "grasp_bottle", summary


def test_teleop_episodes_are_recorded_with_the_scripted_format(recorded):
    root, summary = recorded
    assert (summary.attempted, summary.saved, summary.successes) == (2, 2, 1), summary.line()
    assert summary.discarded == 1 and summary.stopped and not summary.interrupted
    assert "1 discarded" in summary.line() and "stopped by the operator" in summary.line()
    dataset = LeRobotDataset("roboassist/grasp_bottle", root=root)
    cfg = RecordConfig(object="bottle", cameras=CAMERAS, width=32, height=32)
    assert feature_mismatch(skill_features(cfg), dataset.features) is None  # same as the scripted source
    assert dataset.num_episodes == 2 and dataset.fps == 30
    infos = read_episode_infos(root, 2)
    assert [i["seed"] for i in infos] == [SEED, SEED + 1]  # seed 3 redone after the discard
    assert [i["source"] for i in infos] == ["teleop", "teleop"]
    assert [i["success"] for i in infos] == [True, False]
    assert [i["extra"]["ending"] for i in infos] == ["success", "save"]
    assert all(i["extra"]["teleop"] == "keyboard_ee" and i["object"] == "bottle" for i in infos)
    assert infos[1]["extra"]["steps"] == 10  # the redo's 10 frames of 'w', not the discarded 5
    start = int(dataset.meta.episodes["dataset_from_index"][0])
    assert dataset[start]["task"] == instruction("grasp", "bottle", SEED)
    assert dataset[start]["observation.images.head"].shape == (3, 32, 32)


def test_teleop_episode_replays_to_its_states_and_success(recorded):
    root, _ = recorded
    dataset = LeRobotDataset("roboassist/grasp_bottle", root=root)
    table = dataset.hf_dataset.with_format("numpy")
    first = np.asarray(table["episode_index"]) == 0
    actions = np.stack(table["action"])[first]
    states = np.stack(table["observation.state"])[first]
    # the keys moved the arm and closed the hand: 'c' drives the wrap's finger targets near their limit
    assert np.abs(actions[-1, :7] - actions[0, :7]).max() > 0.3
    assert np.all(actions[0, 7:] == 0.0) and np.all(actions[-1, 9:] > 1.0)
    assert_replays_to_first_success("bottle", SEED, states, actions)


def test_episode_keys_are_signals_and_an_ended_script_stops(tmp_path):
    events = QueueKeySource()
    config = KeyboardEETeleopConfig(source="queue", output="ee", calibration_dir=tmp_path)
    teleop = KeyboardEETeleop(config, events=events)
    teleop.connect()
    teleop.read_command()
    assert teleop.episode_signal() is None
    for key, signal in (("enter", EpisodeSignal.SAVE), ("backspace", EpisodeSignal.DISCARD),
                        ("esc", EpisodeSignal.STOP)):  # fmt: skip
        events.press(key)
        teleop.read_command()
        assert teleop.episode_signal() is signal
        events.release(key)
        teleop.read_command()
        assert teleop.episode_signal() is None  # one request per press
    events.press("enter")
    events.press("esc")
    teleop.read_command()
    assert teleop.episode_signal() is EpisodeSignal.STOP  # the strongest request of a poll wins
    script = KeyboardEETeleopConfig(key_script="w:2", output="ee", calibration_dir=tmp_path)
    scripted = KeyboardEETeleop(script)
    assert scripted.config.source == "script" and not scripted.is_live
    scripted.connect()
    signals = []
    for _ in range(3):
        scripted.read_command()
        signals.append(scripted.episode_signal())
    assert signals == [None, None, EpisodeSignal.STOP]


def test_gamepad_control_buttons_signal_on_the_press():
    cfg = GamepadEETeleopConfig()
    released = [False] * 11
    start = [i == cfg.button_save for i in range(11)]
    assert gamepad_signal(start, released, cfg) is EpisodeSignal.SAVE
    assert gamepad_signal(start, start, cfg) is None  # held, not pressed again
    both = [i in (cfg.button_save, cfg.button_stop) for i in range(11)]
    assert gamepad_signal(both, released, cfg) is EpisodeSignal.STOP


@pytest.mark.parametrize(
    ("args", "named"),
    [
        (["--teleop.source=queue"], "teleop.source='queue'"),  # a keyboard nobody can type on
        (["--teleop.type=gamepad_ee"], "teleop."),  # pygame missing, or no joystick
        (["--teleop.key_script=w20"], "teleop.key_script='w20'"),
    ],
)
def test_unusable_devices_are_one_line_errors(tmp_path, capsys, args, named):
    argv = ["record", "--object=bottle", "--source=teleop", "--cameras=[head]", "--width=32",
            "--height=32", f"--root={tmp_path / 'out'}", f"--teleop.calibration_dir={tmp_path / 'calib'}",
            *args]  # fmt: skip
    assert cli_main(argv) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and named in err[0], err
    assert not (tmp_path / "out").exists()
