"""Keyboard end-effector teleoperator: ``--teleop.type=roboassist_keyboard_ee``."""

from roboassist_vla.teleoperators.keyboard_ee.configuration_keyboard_ee import (
    KEYBOARD_EE_TYPE,
    KeyboardEETeleopConfig,
)
from roboassist_vla.teleoperators.keyboard_ee.key_events import (
    PynputKeySource,
    QueueKeySource,
    ScriptedKeySource,
)
from roboassist_vla.teleoperators.keyboard_ee.keyboard_ee import EPISODE_KEYS, KEY_BINDINGS, KeyboardEETeleop

__all__ = [
    "EPISODE_KEYS",
    "KEYBOARD_EE_TYPE",
    "KEY_BINDINGS",
    "KeyboardEETeleop",
    "KeyboardEETeleopConfig",
    "PynputKeySource",
    "QueueKeySource",
    "ScriptedKeySource",
]
