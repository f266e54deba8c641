"""LeRobot config of the gamepad end-effector teleoperator: ``--teleop.type=roboassist_gamepad_ee``."""

from __future__ import annotations

from dataclasses import dataclass

from lerobot.teleoperators.config import TeleoperatorConfig

from roboassist_vla.teleoperators.ee_teleop import EETeleopConfig
from roboassist_vla.teleoperators.exceptions import TeleopConfigError

GAMEPAD_EE_TYPE = "roboassist_gamepad_ee"


@TeleoperatorConfig.register_subclass(GAMEPAD_EE_TYPE)
@dataclass
class GamepadEETeleopConfig(EETeleopConfig):
    """Gamepad end-effector teleop through a pygame joystick (defaults: an Xbox-style pad under SDL2
    on Linux: axes 0/1 left stick, 2 left trigger, 3/4 right stick, 5 right trigger).

    Attributes:
        joystick_index: which joystick pygame opens.
        deadzone: stick deflections below this (of full scale) count as zero.
        axis_left_x, axis_left_y, axis_right_x, axis_right_y: stick axes.
        axis_trigger: the trigger whose pull is the hand closure (-1 released .. +1 pulled); with
            ``palms="two"`` the right hand's.
        axis_left_trigger: with ``palms="two"``, the trigger whose pull is the left hand's closure.
        button_roll_plus, button_roll_minus: buttons that roll the palm (about x).
        button_base_left, button_base_right: buttons that move the base sideways.
        button_mode: with ``palms="two"``, cycles the palm mode (both -> left -> right) on the press
            (Y on an Xbox-style pad).
        button_squeeze, button_spread: with ``palms="two"``, drive the palms the mode selects toward
            / away from each other (A and the left stick's click).
        button_save, button_discard, button_stop: episode control in ``roboassist record``
            (start, back, guide on an Xbox-style pad): save / discard and redo / stop.
    """

    joystick_index: int = 0
    deadzone: float = 0.1
    axis_left_x: int = 0
    axis_left_y: int = 1
    axis_right_x: int = 3
    axis_right_y: int = 4
    axis_trigger: int = 5
    axis_left_trigger: int = 2
    button_roll_plus: int = 1
    button_roll_minus: int = 2
    button_base_left: int = 4
    button_base_right: int = 5
    button_mode: int = 3
    button_squeeze: int = 0
    button_spread: int = 9
    button_save: int = 7
    button_discard: int = 6
    button_stop: int = 8

    def __post_init__(self) -> None:
        super().__post_init__()
        if not 0.0 <= self.deadzone < 1.0:
            raise TeleopConfigError("teleop.deadzone", self.deadzone, "in [0, 1)")
