"""Fixtures: the simulated G1 as a LeRobot robot (state only unless a test asks for cameras) and the
keyboard end-effector teleoperator fed by injected key events."""

from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from roboassist_vla.robots import SimG1, SimG1Config
from roboassist_vla.teleoperators import KeyboardEETeleop, KeyboardEETeleopConfig, QueueKeySource


def make_robot(tmp_path: Path, **changes) -> SimG1:
    fields = {"task": "grasp_bottle", "seed": 0, "camera_names": "", "calibration_dir": tmp_path / "calib"}
    return SimG1(SimG1Config(**{**fields, **changes}))


@pytest.fixture
def new_robot(tmp_path: Path):
    """Build (not connect) a robot with config changes: ``new_robot(task="workflow")``."""
    return lambda **changes: make_robot(tmp_path, **changes)


@pytest.fixture
def robot(tmp_path: Path) -> Iterator[SimG1]:
    robot = make_robot(tmp_path)
    robot.connect()
    yield robot
    if robot.is_connected:
        robot.disconnect()


@pytest.fixture
def keyboard(tmp_path: Path) -> Iterator[KeyboardEETeleop]:
    teleop = KeyboardEETeleop(
        KeyboardEETeleopConfig(source="queue", calibration_dir=tmp_path / "calib"), events=QueueKeySource()
    )
    teleop.connect()
    yield teleop
    teleop.disconnect()


def drive_loop(robot: SimG1, teleop: KeyboardEETeleop, steps: int) -> list[dict[str, float]]:
    """The LeRobot teleop loop (observation, teleop action, send) for ``steps`` control periods;
    returns the actions the robot applied."""
    applied = []
    for _ in range(steps):
        robot.get_observation()
        applied.append(robot.send_action(teleop.get_action()))
    return applied


def hold_key_loop(
    robot: SimG1, teleop: KeyboardEETeleop, key: str, steps: int, settle: int = 10
) -> np.ndarray:
    """Hold ``key`` for ``steps`` control periods, release, let the arm settle; the palm's displacement
    (m, robot frame)."""
    start = robot.palm_position()
    teleop.events.press(key)
    drive_loop(robot, teleop, steps)
    teleop.events.release(key)
    drive_loop(robot, teleop, settle)
    return robot.palm_position() - start


@pytest.fixture
def drive():
    return drive_loop


@pytest.fixture
def hold_key():
    return hold_key_loop
