"""LeRobot plugin shim: importing it registers RoboAssist's simulated G1 and its teleoperators.

lerobot's CLIs import this module at start-up when its distribution is installed (they import every
installed distribution named ``lerobot_robot_*``); it only re-exports the real packages, whose import
registers ``--robot.type=roboassist_sim_g1`` and ``--teleop.type=roboassist_{keyboard,gamepad}_ee``.
"""

from roboassist_vla.robots import SimG1, SimG1Config
from roboassist_vla.teleoperators import (
    GamepadEETeleop,
    GamepadEETeleopConfig,
    KeyboardEETeleop,
    KeyboardEETeleopConfig,
)

__all__ = [
    "GamepadEETeleop",
    "GamepadEETeleopConfig",
    "KeyboardEETeleop",
    "KeyboardEETeleopConfig",
    "SimG1",
    "SimG1Config",
]
