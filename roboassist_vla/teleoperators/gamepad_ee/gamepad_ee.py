"""Gamepad end-effector teleoperator (pygame joystick).

Mapping (robot frame: x forward, y left, z up; full deflection = the config's speeds):

- left stick: palm forward/back (up = +x) and left/right (left = +y);
- right stick: palm up/down (up = +z) and yaw (left = +);
- buttons ``button_roll_plus`` / ``button_roll_minus``: palm roll; the right trigger: hand closure;
- d-pad: base forward/back and turn; shoulder buttons: base sideways;
- with ``teleop.palms="two"`` (both palms, :mod:`~..bimanual_command`): ``button_mode`` (Y) cycles
  the palm mode (both -> left -> right) on the press; ``button_squeeze`` (A) / ``button_spread``
  (left stick click) drive the palms the mode selects toward / away from each other; the left and
  right triggers close the left and right hand;
- start / back / guide (``button_save`` / ``button_discard`` / ``button_stop``): save the episode,
  discard and redo it, stop recording (``roboassist record --source=teleop``), on the press.

:func:`gamepad_command`, :func:`gamepad_bimanual_command`, :func:`gamepad_signal` and
:func:`gamepad_mode` are the pure mappings from a pad's readings;
:class:`GamepadEETeleop` reads a pygame joystick. pygame is not a dependency of this project:
without it ``connect`` raises a one-line :class:`~roboassist_vla.teleoperators.exceptions.TeleopDeviceError`.
"""

from __future__ import annotations

import importlib.util
from collections.abc import Sequence
from typing import Any

import numpy as np

from roboassist_vla.teleoperators.bimanual_command import BimanualEECommand, next_mode, palm_mode_command
from roboassist_vla.teleoperators.ee_command import EECommand
from roboassist_vla.teleoperators.ee_teleop import EETeleoperator
from roboassist_vla.teleoperators.episode_control import EpisodeSignal
from roboassist_vla.teleoperators.exceptions import TeleopDeviceError
from roboassist_vla.teleoperators.gamepad_ee.configuration_gamepad_ee import (
    GAMEPAD_EE_TYPE,
    GamepadEETeleopConfig,
)


def gamepad_command(
    axes: Sequence[float], buttons: Sequence[bool], hat: tuple[int, int], cfg: GamepadEETeleopConfig
) -> EECommand:
    """The command of one reading: ``axes`` in [-1, 1] (pygame: stick up is negative), ``buttons``
    pressed flags, ``hat`` the d-pad (x right +, y up +)."""

    def axis(i: int) -> float:
        value = float(axes[i]) if i < len(axes) else 0.0
        return 0.0 if abs(value) < cfg.deadzone else value

    def button(i: int) -> float:
        return 1.0 if i < len(buttons) and buttons[i] else 0.0

    v, w = cfg.linear_speed, cfg.angular_speed
    return EECommand(
        linear=(-v * axis(cfg.axis_left_y), -v * axis(cfg.axis_left_x), -v * axis(cfg.axis_right_y)),
        angular=(w * (button(cfg.button_roll_plus) - button(cfg.button_roll_minus)), 0.0,
                 -w * axis(cfg.axis_right_x)),
        hand_closure=_pull(axes, cfg.axis_trigger),
        base=(cfg.base_speed * hat[1],
              cfg.base_speed * (button(cfg.button_base_left) - button(cfg.button_base_right)),
              -cfg.base_turn_speed * hat[0]),
    )  # fmt: skip


def gamepad_bimanual_command(
    axes: Sequence[float],
    buttons: Sequence[bool],
    hat: tuple[int, int],
    cfg: GamepadEETeleopConfig,
    mode: str,
) -> BimanualEECommand:
    """The two-palm command of one reading in palm ``mode`` (arguments as :func:`gamepad_command`)."""
    one = gamepad_command(axes, buttons, hat, cfg)
    squeeze = float(_pressed(buttons, cfg.button_squeeze)) - float(_pressed(buttons, cfg.button_spread))
    closure = {"left": _pull(axes, cfg.axis_left_trigger), "right": _pull(axes, cfg.axis_trigger)}
    return palm_mode_command(mode, one.linear, one.angular, cfg.linear_speed * squeeze, closure, one.base)


def gamepad_mode(
    buttons: Sequence[bool], previous: Sequence[bool], cfg: GamepadEETeleopConfig, mode: str
) -> str:
    """The palm mode after a reading: the next one when ``button_mode`` is pressed now and not in the
    ``previous`` reading, else ``mode``."""
    pressed = _pressed(buttons, cfg.button_mode) and not _pressed(previous, cfg.button_mode)
    return next_mode(mode) if pressed else mode


def _pressed(buttons: Sequence[bool], index: int) -> bool:
    return index < len(buttons) and bool(buttons[index])


def _pull(axes: Sequence[float], index: int) -> float:
    """A trigger's pull in [0, 1] (pygame: -1 released .. +1 pulled; a missing axis is released)."""
    value = float(axes[index]) if index < len(axes) else -1.0
    return float(np.clip((value + 1.0) / 2.0, 0.0, 1.0))


def gamepad_signal(
    buttons: Sequence[bool], previous: Sequence[bool], cfg: GamepadEETeleopConfig
) -> EpisodeSignal | None:
    """The episode-control request of a reading: a control button pressed now and not in the
    ``previous`` reading (stop before discard before save when several are)."""

    def pressed(i: int) -> bool:
        return i < len(buttons) and bool(buttons[i]) and not (i < len(previous) and previous[i])

    for index, signal in ((cfg.button_stop, EpisodeSignal.STOP), (cfg.button_discard, EpisodeSignal.DISCARD),
                          (cfg.button_save, EpisodeSignal.SAVE)):  # fmt: skip
        if pressed(index):
            return signal
    return None


class GamepadEETeleop(EETeleoperator):
    """Gamepad end-effector teleop through pygame's joystick module."""

    config_class = GamepadEETeleopConfig
    name = GAMEPAD_EE_TYPE

    def __init__(self, config: GamepadEETeleopConfig) -> None:
        super().__init__(config)
        self.config: GamepadEETeleopConfig = config
        self._pygame: Any = None
        self._joystick: Any = None
        self._buttons: list[bool] = []
        self._signal: EpisodeSignal | None = None

    @property
    def is_connected(self) -> bool:
        return self._joystick is not None

    def connect(self, calibrate: bool = True) -> None:
        del calibrate
        if importlib.util.find_spec("pygame") is None:
            raise TeleopDeviceError(
                f"teleop.type={GAMEPAD_EE_TYPE} needs pygame to read the gamepad; it is not installed "
                "(pip install pygame)"
            )
        import pygame

        pygame.init()
        pygame.joystick.init()
        count = pygame.joystick.get_count()
        if self.config.joystick_index >= count:
            raise TeleopDeviceError(
                f"teleop.joystick_index={self.config.joystick_index}: pygame sees {count} joystick(s)"
            )
        self._pygame = pygame
        self._joystick = pygame.joystick.Joystick(self.config.joystick_index)
        self._joystick.init()

    def disconnect(self) -> None:
        if self._joystick is not None:
            self._joystick.quit()
            self._joystick = None
        if self._pygame is not None:
            self._pygame.joystick.quit()
            self._pygame = None

    def read_command(self) -> EECommand:
        axes, buttons, hat = self._read_pad()
        return gamepad_command(axes, buttons, hat, self.config)

    def read_bimanual_command(self) -> BimanualEECommand:
        axes, buttons, hat = self._read_pad()
        return gamepad_bimanual_command(axes, buttons, hat, self.config, self.mode)

    def _read_pad(self) -> tuple[list[float], list[bool], tuple[int, int]]:
        """The pad's axes, buttons and d-pad now; updates the episode signal and the palm mode."""
        pad = self._joystick
        self._pygame.event.pump()  # pygame refreshes joystick state only while events are pumped
        axes = [pad.get_axis(i) for i in range(pad.get_numaxes())]
        buttons = [bool(pad.get_button(i)) for i in range(pad.get_numbuttons())]
        hat = tuple(pad.get_hat(0)) if pad.get_numhats() else (0, 0)
        self._signal = gamepad_signal(buttons, self._buttons, self.config)
        self.mode = gamepad_mode(buttons, self._buttons, self.config, self.mode)
        self._buttons = buttons
        return axes, buttons, hat  # type: ignore[return-value]

    def episode_signal(self) -> EpisodeSignal | None:
        return self._signal
