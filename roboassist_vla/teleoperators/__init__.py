"""End-effector teleoperators as LeRobot :class:`~lerobot.teleoperators.Teleoperator` plugins.

``keyboard_ee`` (``--teleop.type=roboassist_keyboard_ee``) and ``gamepad_ee``
(``--teleop.type=roboassist_gamepad_ee``) read a device into an end-effector command
(:mod:`.ee_command`: palm velocity, hand closure, base velocity). Stock LeRobot CLIs load them with
``--teleop.discover_packages_path=roboassist_vla.teleoperators``.
"""

from roboassist_vla.teleoperators.ee_command import EECommand
from roboassist_vla.teleoperators.gamepad_ee import GamepadEETeleop, GamepadEETeleopConfig
from roboassist_vla.teleoperators.keyboard_ee import KeyboardEETeleop, KeyboardEETeleopConfig, QueueKeySource

__all__ = [
    "EECommand",
    "GamepadEETeleop",
    "GamepadEETeleopConfig",
    "KeyboardEETeleop",
    "KeyboardEETeleopConfig",
    "QueueKeySource",
]
