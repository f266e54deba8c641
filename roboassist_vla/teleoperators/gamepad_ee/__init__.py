"""Gamepad end-effector teleoperator: ``--teleop.type=roboassist_gamepad_ee`` (needs pygame)."""

from roboassist_vla.teleoperators.gamepad_ee.configuration_gamepad_ee import (
    GAMEPAD_EE_TYPE,
    GamepadEETeleopConfig,
)
from roboassist_vla.teleoperators.gamepad_ee.gamepad_ee import (
    GamepadEETeleop,
    gamepad_bimanual_command,
    gamepad_command,
    gamepad_mode,
    gamepad_signal,
)

__all__ = [
    "GAMEPAD_EE_TYPE",
    "GamepadEETeleop",
    "GamepadEETeleopConfig",
    "gamepad_bimanual_command",
    "gamepad_command",
    "gamepad_mode",
    "gamepad_signal",
]
