"""End-effector teleoperators as LeRobot :class:`~lerobot.teleoperators.Teleoperator` plugins.

``keyboard_ee`` (``--teleop.type=roboassist_keyboard_ee``) and ``gamepad_ee``
(``--teleop.type=roboassist_gamepad_ee``) read a device into an end-effector command
(:mod:`.ee_command`: palm velocity, hand closure, base velocity; or with ``--teleop.palms=two`` both
palms of a two-hand class, :mod:`.bimanual_command`, switched by a mode key). Stock LeRobot CLIs load
them with ``--teleop.discover_packages_path=roboassist_vla.teleoperators``.
"""

from roboassist_vla.teleoperators.bimanual_command import PALM_MODES, BimanualEECommand
from roboassist_vla.teleoperators.ee_command import EECommand
from roboassist_vla.teleoperators.gamepad_ee import GamepadEETeleop, GamepadEETeleopConfig
from roboassist_vla.teleoperators.keyboard_ee import KeyboardEETeleop, KeyboardEETeleopConfig, QueueKeySource

__all__ = [
    "PALM_MODES",
    "BimanualEECommand",
    "EECommand",
    "GamepadEETeleop",
    "GamepadEETeleopConfig",
    "KeyboardEETeleop",
    "KeyboardEETeleopConfig",
    "QueueKeySource",
]
