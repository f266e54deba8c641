"""Teleop of the two-hand classes: one keyboard drives both palms through a palm mode (both / left /
right, switched by the mode key), recorded headless by a key script into a real LeRobotDataset with
the same 26-dim features as the scripted two-hand expert's dataset (real MuJoCo, mink IK, AV1 video)."""

import itertools
import shutil

import draccus
import numpy as np
import pytest
from lerobot.datasets.lerobot_dataset import LeRobotDataset

from roboassist_vla.cli import main as cli_main
from roboassist_vla.control import ArmIK, ArmIKConfig
from roboassist_vla.data.collection import RecordConfig, record
from roboassist_vla.data.episode_log import read_episode_infos
from roboassist_vla.data.teleop_source import TeleopSession
from roboassist_vla.envs.tasks import GraspEnv, PlaceEnv
from roboassist_vla.sim.scene.contacts import touching
from roboassist_vla.teleoperators.bimanual_command import (
    BIMANUAL_COMMAND_KEYS,
    BimanualEECommand,
    palm_mode_command,
)
from roboassist_vla.teleoperators.ee_command import EECommand
from roboassist_vla.teleoperators.exceptions import TeleopConfigError
from roboassist_vla.teleoperators.gamepad_ee import (
    GamepadEETeleopConfig,
    gamepad_bimanual_command,
    gamepad_mode,
)
from roboassist_vla.teleoperators.keyboard_ee import KeyboardEETeleop, KeyboardEETeleopConfig, QueueKeySource

from .replay import assert_replays_to_first_success

BOX = "aluminum_box"
SEED = 0
ARGS = ["--skill=grasp", f"--object={BOX}", f"--seed={SEED}", "--episodes=1", "--cameras=[head]",
        "--width=32", "--height=32", "--keep_failures=true", "--progress=false"]  # fmt: skip
# Each segment holds a key for 12 frames (0.04 m of command at 0.1 m/s and 30 fps), then 8 still
# frames let the arms' PD catch up; "m" switches the palm mode (both -> left -> right -> both).
SEGMENTS = (("both", "t"), ("left", "w"), ("right", "w"), ("both", "z"))
SCRIPT = "t:12,_:8,m:1,w:12,_:8,m:1,w:12,_:8,m:1,z:12,_:8,c:5,enter:1"
# The frame (observation before the step) at the start of each segment, and after the last one.
BOUNDS = (0, 20, 41, 62, 83)
COMMANDED = 12 * 0.1 / 30  # m
# Seed 0's box lifted from the start pose (0.1 m/s, 0.6 rad/s, 30 fps): level both palms (i) and roll
# them palm-up (u, the left mirrored), spread them (x), the right one further out (m m: right mode, d),
# both forward (w) and down under the handles (g), squeeze in under them (z), close (c), lift (t): the
# grasp predicate holds during the lift (measured: frame 310). A "_" between the two "m" makes them two
# presses. Open loop, so it fits seed 0 only (seeds 0-5: seeds 0 and 5 lifted).
LIFT_KEYS = "i:26,u:81,x:18,m:1,_:1,m:1,d:18,m:1,w:46,_:10,g:48,_:10,z:8,_:8,c:10,t:50"


@pytest.fixture(scope="module")
def datasets(tmp_path_factory):
    """(teleop dataset, scripted dataset, teleop root, scripted collection root): one key-scripted
    two-hand episode and three frames of the scripted two-hand grasp expert, each recorded by
    ``roboassist record``."""
    tmp = tmp_path_factory.mktemp("bimanual_teleop")
    teleop_args = [*ARGS, "--source=teleop", f"--root={tmp / 'teleop'}", "--teleop.type=keyboard_ee",
                   f"--teleop.key_script={SCRIPT}", f"--teleop.calibration_dir={tmp / 'calib'}"]  # fmt: skip
    summary = record(draccus.parse(RecordConfig, args=teleop_args))
    assert (summary.attempted, summary.saved) == (1, 1), summary.line()
    record(draccus.parse(RecordConfig, args=[*ARGS, "--source=scripted", "--max_steps=3",
                                             f"--root={tmp / 'scripted'}"]))  # fmt: skip
    root = tmp / "teleop" / "roboassist" / f"grasp_{BOX}"
    teleop = LeRobotDataset(f"roboassist/grasp_{BOX}", root=root)
    scripted = LeRobotDataset(
        f"roboassist/grasp_{BOX}", root=tmp / "scripted" / "roboassist" / f"grasp_{BOX}"
    )
    return teleop, scripted, root, tmp / "scripted"


def columns(dataset: LeRobotDataset) -> tuple[np.ndarray, np.ndarray]:
    table = dataset.hf_dataset.with_format("numpy")
    return np.stack(table["observation.state"]), np.stack(table["action"])


def test_a_two_hand_teleop_episode_has_the_scripted_experts_features(datasets):
    teleop, scripted, root, _ = datasets
    assert teleop.meta.features == scripted.meta.features  # same keys, shapes, names, video settings
    assert teleop.meta.features["action"]["shape"] == (26,)
    _, actions = columns(teleop)
    assert actions.shape == (88, 26)  # one frame per scripted poll before the save
    info = read_episode_infos(root, 1)[0]
    assert (info["source"], info["object"], info["extra"]["ending"]) == ("teleop", BOX, "save")
    # closure 0 is the two-hand preshape (the box's thumbs set as posts), as the expert starts
    np.testing.assert_allclose(actions[0, 7:13], columns(scripted)[1][0, 7:13], atol=1e-6)
    np.testing.assert_allclose(actions[0, 20:26], columns(scripted)[1][0, 20:26], atol=1e-6)
    # 'c' in the both mode closed both hands (the fingers toward the two-hand closed shape)
    assert np.all(actions[-1, 9:13] > actions[0, 9:13] + 0.1) and np.all(
        actions[-1, 22:26] > actions[0, 22:26] + 0.1
    )


def test_both_palms_moved_in_the_mode_the_keys_chose(datasets):
    teleop, *_ = datasets
    states, _ = columns(teleop)
    env = GraspEnv(BOX, obs_type="state")
    try:
        env.reset(seed=SEED)
        ik = ArmIK(env.model, env.scene.robot, ArmIKConfig(), mocap_source=env.data)
        arm_qpos = {s: [env.model.joint(j).qposadr[0] for j in env.layout.arm_joints()[7 * i : 7 * i + 7]]
                    for i, s in enumerate(("left", "right"))}  # fmt: skip

        def palms(frame: int) -> dict[str, np.ndarray]:
            qpos = env.data.qpos.copy()
            qpos[arm_qpos["left"]], qpos[arm_qpos["right"]] = states[frame, 0:7], states[frame, 13:20]
            return {s: ik.palm_pose(qpos, s).translation() for s in ("left", "right")}

        moves = [
            {s: palms(b)[s] - palms(a)[s] for s in ("left", "right")} for a, b in itertools.pairwise(BOUNDS)
        ]
    finally:
        env.close()
    up, left_forward, right_forward, squeeze = moves
    for side in ("left", "right"):  # both: the pair rises together
        assert 0.6 * COMMANDED < up[side][2] < 1.15 * COMMANDED, up
        assert np.linalg.norm(up[side][:2]) < 0.2 * COMMANDED, up
    for moved, still in ((left_forward, "right"), (right_forward, "left")):  # one palm only
        active = "left" if still == "right" else "right"
        assert 0.6 * COMMANDED < moved[active][0] < 1.15 * COMMANDED, moved
        assert np.linalg.norm(moved[still]) < 0.1 * COMMANDED, moved
    # both again, squeeze: each palm toward the other along y
    assert 0.6 * COMMANDED < -squeeze["left"][1] < 1.15 * COMMANDED, squeeze
    assert 0.6 * COMMANDED < squeeze["right"][1] < 1.15 * COMMANDED, squeeze


def test_the_two_hand_episode_replays_to_its_states(datasets):
    teleop, *_ = datasets
    states, actions = columns(teleop)
    env = GraspEnv(BOX, obs_type="state")
    try:
        obs, _ = env.reset(seed=SEED)
        for state, action in zip(states, actions, strict=True):
            np.testing.assert_allclose(obs["agent_pos"], state, atol=1e-6)
            obs, *_ = env.step(action)
    finally:
        env.close()


def test_a_key_scripted_box_lift_succeeds_and_replays_to_success(tmp_path):
    args = [*ARGS, "--source=teleop", f"--root={tmp_path}", f"--teleop.key_script={LIFT_KEYS}",
            f"--teleop.calibration_dir={tmp_path / 'calib'}"]  # fmt: skip
    summary = record(draccus.parse(RecordConfig, args=args))
    assert (summary.saved, summary.successes) == (1, 1), summary.line()
    root = tmp_path / "roboassist" / f"grasp_{BOX}"
    assert read_episode_infos(root, 1)[0]["extra"]["ending"] == "success"
    states, actions = columns(LeRobotDataset(f"roboassist/grasp_{BOX}", root=root))
    assert_replays_to_first_success(BOX, SEED, states, actions)


def test_teleop_episodes_append_to_the_scripted_experts_dataset(datasets, tmp_path):
    """[G] trains on a mix: a teleop run resumes the scripted two-hand dataset (same features)."""
    collection = tmp_path / "mix"
    shutil.copytree(datasets[3], collection)
    args = [*ARGS, "--source=teleop", f"--root={collection}", "--resume=true",
            "--teleop.key_script=t:4,enter:1", f"--teleop.calibration_dir={tmp_path / 'calib'}"]  # fmt: skip
    summary = record(draccus.parse(RecordConfig, args=args))
    # seed 0 is in the dataset, but the expert's: a teleop episode of it is still to record
    assert summary.saved == 1 and summary.skipped == 0, summary.line()
    root = collection / "roboassist" / f"grasp_{BOX}"
    mixed = LeRobotDataset(f"roboassist/grasp_{BOX}", root=root)
    assert mixed.num_episodes == 2 and mixed.num_frames == 3 + 4
    assert [i["source"] for i in read_episode_infos(root, 2)] == ["scripted", "teleop"]


@pytest.mark.parametrize("name", [BOX, "surgical_drape"])
def test_a_two_hand_place_starts_holding_with_both_hands(tmp_path, name):
    """The place of a two-hand class starts from its held start: the arms at its squeeze targets, the
    hands closed; with no key pressed the object stays in both hands, off the table."""
    env = PlaceEnv(name, cameras=("head",), observation_width=32, observation_height=32)
    device = KeyboardEETeleopConfig(key_script="_:20,enter:1", calibration_dir=tmp_path)
    session = TeleopSession(env, device, name, viewer=False)
    try:
        episode = session.episode(SEED, 100)
        first = episode.frames[0]["action"]
        start = env.held_start
        arms = [start.arm_targets[j] for j in env.layout.arm_joints()]
        np.testing.assert_allclose(np.concatenate([first[0:7], first[13:20]]), arms, atol=1e-6)
        _, geoms = env.object_ids(name)
        assert all(touching(env.data, geoms, env.hand_geoms(s)) for s in ("left", "right"))
        top = env.model.geom(env.scene.tables["handover_table"].top_geom).id
        assert not touching(env.data, geoms, np.array([top]))
    finally:
        session.close()
        env.close()


def test_the_mode_key_cycles_the_palm_modes(tmp_path):
    events = QueueKeySource()
    config = KeyboardEETeleopConfig(source="queue", output="ee", palms="two", calibration_dir=tmp_path)
    teleop = KeyboardEETeleop(config, events=events)
    teleop.connect()
    assert teleop.action_features == dict.fromkeys(BIMANUAL_COMMAND_KEYS, float)
    modes = []
    for _ in range(4):
        events.press("m")
        events.press("m")  # the OS's key repeat while held: one switch per press
        teleop.read_bimanual_command()
        modes.append(teleop.mode)
        events.release("m")
        teleop.read_bimanual_command()
    assert modes == ["left", "right", "both", "left"]
    events.press("w")
    action = teleop.get_action()  # left mode: only the left palm moves
    assert set(action) == set(BIMANUAL_COMMAND_KEYS)
    assert action["left.ee.vx"] == config.linear_speed and action["right.ee.vx"] == 0.0
    teleop.start_episode()
    assert teleop.mode == "both"  # each episode starts in teleop.mode


def test_the_both_mode_moves_the_pair_together_and_mirrors_turns():
    closure = {"left": 0.25, "right": 0.75}  # numbers exact in binary: the sums compare exactly
    both = palm_mode_command("both", (0.5, 0.25, 0.0), (0.5, 0.25, 0.125), 0.125, closure)
    assert both.right == EECommand((0.5, 0.375, 0.0), (0.5, 0.25, 0.125), 0.75)  # squeezed toward +y
    assert both.left.linear == (0.5, 0.125, 0.0) and both.left.angular == (-0.5, 0.25, -0.125)  # mirrored
    assert both.left.hand_closure == 0.25
    right = palm_mode_command("right", (0.5, 0.0, 0.0), (0.0, 0.0, 0.125), 0.125, closure)
    assert right.left.linear == right.left.angular == (0.0, 0.0, 0.0) and right.left.hand_closure == 0.25
    assert right.right.linear == (0.5, 0.125, 0.0) and right.right.angular == (0.0, 0.0, 0.125)
    assert BimanualEECommand.from_action(both.to_action()) == both


def test_the_gamepad_switches_mode_on_the_press_and_closes_each_hand_with_its_trigger():
    cfg = GamepadEETeleopConfig(palms="two")
    released = [False] * 11
    mode_down = [i == cfg.button_mode for i in range(11)]
    assert gamepad_mode(mode_down, released, cfg, "both") == "left"
    assert gamepad_mode(mode_down, mode_down, cfg, "left") == "left"  # held, not pressed again
    axes = [0.0] * 6
    axes[cfg.axis_left_trigger], axes[cfg.axis_trigger] = 1.0, -1.0  # left pulled, right released
    squeeze = [i == cfg.button_squeeze for i in range(11)]
    command = gamepad_bimanual_command(axes, squeeze, (0, 0), cfg, "both")
    assert command.left.hand_closure == 1.0 and command.right.hand_closure == 0.0
    assert command.left.linear[1] == -cfg.linear_speed and command.right.linear[1] == cfg.linear_speed


@pytest.mark.parametrize("config", [KeyboardEETeleopConfig, GamepadEETeleopConfig])
@pytest.mark.parametrize(
    ("changes", "field"), [({"mode": "sideways"}, "teleop.mode"), ({"palms": "3"}, "teleop.palms")]
)
def test_a_bad_palm_setting_names_the_field(config, changes, field):
    with pytest.raises(TeleopConfigError, match=rf"^{field}="):
        config(**changes)


def test_a_bad_mode_flag_is_a_one_line_error(tmp_path, capsys):
    argv = ["record", f"--object={BOX}", "--source=teleop", "--cameras=[head]", "--width=32", "--height=32",
            f"--root={tmp_path / 'out'}", f"--teleop.calibration_dir={tmp_path / 'calib'}",
            "--teleop.key_script=w:2", "--teleop.mode=sideways"]  # fmt: skip
    assert cli_main(argv) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "teleop.mode='sideways'" in err[0], err
    assert not (tmp_path / "out").exists()


def test_the_lerobot_robot_records_joint_targets_of_both_arms(new_robot, drive, tmp_path):
    """``lerobot-record``'s loop on the sim G1 of the box grasp: the two-palm keyboard's action is the
    robot's 26 joint targets, and in the left mode only the left palm follows 'w'."""
    robot = new_robot(task=f"grasp_{BOX}")
    robot.connect()
    try:
        config = KeyboardEETeleopConfig(source="queue", palms="two", mode="left", calibration_dir=tmp_path)
        teleop = KeyboardEETeleop(config, events=QueueKeySource())
        teleop.connect()
        assert teleop.action_features == robot.action_features and len(robot.action_features) == 26
        start = {s: robot.ee_control.palm_position(s) for s in ("left", "right")}
        teleop.events.press("w")
        drive(robot, teleop, 12)
        teleop.events.release("w")
        drive(robot, teleop, 8)
        moved = {s: robot.ee_control.palm_position(s) - start[s] for s in ("left", "right")}
        assert 0.6 * COMMANDED < moved["left"][0] < 1.15 * COMMANDED, moved
        assert np.linalg.norm(moved["right"]) < 0.1 * COMMANDED, moved
    finally:
        robot.disconnect()
