"""LeRobot config of the keyboard end-effector teleoperator: ``--teleop.type=roboassist_keyboard_ee``."""

from __future__ import annotations

from dataclasses import dataclass

from lerobot.teleoperators.config import TeleoperatorConfig

from roboassist_vla.teleoperators.ee_teleop import EETeleopConfig
from roboassist_vla.teleoperators.exceptions import TeleopConfigError
from roboassist_vla.teleoperators.keyboard_ee.key_events import SOURCES, ScriptedKeySource

KEYBOARD_EE_TYPE = "roboassist_keyboard_ee"


@TeleoperatorConfig.register_subclass(KEYBOARD_EE_TYPE)
@dataclass
class KeyboardEETeleopConfig(EETeleopConfig):
    """Keyboard end-effector teleop (keys: :data:`~.keyboard_ee.KEY_BINDINGS`).

    Attributes:
        source: ``auto`` (pynput when installed and a display exists, else injected events only;
            ``script`` when ``key_script`` is given), ``pynput``, ``queue`` (injected events only) or
            ``script`` (``key_script``).
        key_script: keys held in turn for a number of actions: ``"w:20,c:10,_:5"`` (``_``: no key;
            ``enter`` / ``backspace`` / ``esc`` save / discard / stop in ``roboassist record``).
        hand_step: how much the hand closes (or opens) per action while its key is held, in [0, 1].
    """

    source: str = "auto"
    key_script: str = ""
    hand_step: float = 0.1

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.source == "auto" and self.key_script:
            self.source = "script"
        if self.source not in SOURCES:
            raise TeleopConfigError("teleop.source", self.source, f"one of {list(SOURCES)}")
        if (self.source == "script") != bool(self.key_script):
            raise TeleopConfigError("teleop.key_script", self.key_script, "set iff teleop.source=script")
        ScriptedKeySource(self.key_script)  # a malformed script fails here, naming the field
        if not 0.0 < self.hand_step <= 1.0:
            raise TeleopConfigError("teleop.hand_step", self.hand_step, "in (0, 1]")
