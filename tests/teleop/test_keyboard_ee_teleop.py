"""The keyboard end-effector teleoperator, driven by injected key events, moves the simulated G1's
palm in the commanded direction (real MuJoCo physics and mink IK) and opens/closes the hand."""

import numpy as np
import pytest

from roboassist_vla.robots.exceptions import RobotConfigError
from roboassist_vla.teleoperators.exceptions import TeleopConfigError
from roboassist_vla.teleoperators.keyboard_ee import (
    KeyboardEETeleop,
    KeyboardEETeleopConfig,
    ScriptedKeySource,
)

STEPS = 20


@pytest.mark.parametrize(
    ("key", "axis", "sign"),
    [("w", 0, 1.0), ("s", 0, -1.0), ("a", 1, 1.0), ("d", 1, -1.0), ("t", 2, 1.0), ("g", 2, -1.0)],
)
def test_translation_keys_move_the_palm_along_their_axis(robot, keyboard, hold_key, key, axis, sign):
    commanded = keyboard.config.linear_speed * STEPS * robot.env.control_dt  # m
    moved = hold_key(robot, keyboard, key, STEPS)
    along = sign * moved[axis]
    across = np.linalg.norm(np.delete(moved, axis))
    # The palm follows the commanded straight line: most of the distance, little sideways motion
    # (the arm's PD tracking lags and the IK trades a little position for orientation).
    assert 0.6 * commanded < along < 1.15 * commanded, (key, moved, commanded)
    assert across < 0.3 * commanded, (key, moved)


def test_no_key_holds_the_palm(robot, keyboard, drive):
    start = robot.palm_position()
    drive(robot, keyboard, 15)
    assert np.linalg.norm(robot.palm_position() - start) < 0.005


def test_yaw_key_turns_the_palm_about_z(robot, keyboard, drive):
    ik, qpos = robot.ee_control.ik, robot.env.data.qpos
    before = ik.palm_pose(qpos, "right").rotation()
    keyboard.events.press("j")
    drive(robot, keyboard, 15)
    keyboard.events.release("j")
    drive(robot, keyboard, 10)
    turn = (ik.palm_pose(qpos, "right").rotation() @ before.inverse()).log()  # robot-frame axis-angle
    commanded = keyboard.config.angular_speed * 15 * robot.env.control_dt
    assert 0.6 * commanded < turn[2] < 1.15 * commanded, turn
    assert np.linalg.norm(turn[:2]) < 0.3 * commanded, turn


def test_hand_keys_close_and_open_the_hand(robot, keyboard, drive):
    fingers = [
        n for n in robot.action_features if n.endswith(("index.pos", "middle.pos", "ring.pos", "little.pos"))
    ]
    finger_joints = fingers  # a motor's observed .pos is the position of the joint its actuator drives
    keyboard.events.press("c")
    closed = drive(robot, keyboard, 15)[-1]
    keyboard.events.release("c")
    drive(robot, keyboard, 10)
    flexed = robot.get_observation()
    assert all(closed[f] > 1.0 for f in fingers), closed  # servo targets near the 1.47 rad limit
    assert all(flexed[j] > 0.5 for j in finger_joints), flexed  # and the fingers actually curled
    keyboard.events.press("v")
    opened = drive(robot, keyboard, 15)[-1]
    keyboard.events.release("v")
    drive(robot, keyboard, 15)
    assert all(opened[f] == 0.0 for f in fingers), opened
    assert all(robot.get_observation()[j] < flexed[j] - 0.3 for j in finger_joints)


def test_opposite_keys_cancel(keyboard):
    keyboard.events.press("w")
    keyboard.events.press("s")
    command = keyboard.read_command()
    assert command.linear == (0.0, 0.0, 0.0)


def test_scripted_key_source_holds_each_key_in_turn():
    source = ScriptedKeySource("w:2,_:1,c:1")
    source.start()
    events = [source.poll() for _ in range(5)]
    assert events == [[("w", True)], [], [("w", False)], [("c", True)], [("c", False)]]


@pytest.mark.parametrize(
    ("changes", "field"),
    [
        ({"source": "joystick"}, "teleop.source"),
        ({"source": "script", "key_script": "w20"}, "teleop.key_script"),
        ({"source": "script"}, "teleop.key_script"),
        ({"output": "torques"}, "teleop.output"),
        ({"linear_speed": -1.0}, "teleop.linear_speed"),
    ],
)
def test_bad_config_names_the_field(changes, field):
    with pytest.raises(TeleopConfigError, match=rf"^{field}="):
        KeyboardEETeleopConfig(**changes)


def test_joint_output_needs_a_connected_robot(tmp_path):
    teleop = KeyboardEETeleop(KeyboardEETeleopConfig(source="queue", calibration_dir=tmp_path))
    teleop.connect()
    with pytest.raises(RobotConfigError, match=r"^teleop\.robot_id="):
        teleop.get_action()


def test_goal_stops_when_the_hand_is_blocked(robot, keyboard, drive):
    """Held down for 0.25 m of command (the palm starts 0.24 m above the pelvis, over the sterile table),
    the palm is blocked and the goal stays within max_lead of it, so the reverse key lifts it at once."""
    keyboard.events.press("g")
    drive(robot, keyboard, 75)
    keyboard.events.release("g")
    palm = robot.palm_position()
    goal = robot.ee_control.goal.translation()
    assert palm[2] > 0.02  # blocked well above where 0.25 m of command would have taken it
    assert np.linalg.norm(goal - palm) <= robot.config.max_lead + 1e-6
    keyboard.events.press("t")
    drive(robot, keyboard, 10)
    assert robot.palm_position()[2] - palm[2] > 0.01


def test_joint_output_picks_the_robot_by_id(new_robot, tmp_path):
    first, second = new_robot(id="a"), new_robot(id="b", task="place")
    first.connect()
    second.connect()
    try:
        ambiguous = KeyboardEETeleop(KeyboardEETeleopConfig(source="queue", calibration_dir=tmp_path))
        ambiguous.connect()
        with pytest.raises(RobotConfigError, match=r"^teleop\.robot_id=None"):
            ambiguous.get_action()
        config = KeyboardEETeleopConfig(source="queue", robot_id="b", calibration_dir=tmp_path)
        chosen = KeyboardEETeleop(config)
        chosen.connect()
        assert chosen.get_action().keys() == second.action_features.keys()
        assert chosen.action_features == second.action_features
    finally:
        first.disconnect()
        second.disconnect()
