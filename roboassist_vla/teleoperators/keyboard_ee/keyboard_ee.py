"""Keyboard end-effector teleoperator: held keys move the palm, the hand and the base.

Key bindings (:data:`KEY_BINDINGS`; robot frame: x forward, y left, z up). Held keys command full
speed along their axis (``teleop.linear_speed`` m/s, ``angular_speed`` rad/s, ``base_speed`` m/s,
``base_turn_speed`` rad/s); opposite keys cancel.

====================  =================================
``w`` / ``s``          palm forward / back (x)
``a`` / ``d``          palm left / right (y)
``t`` / ``g``          palm up / down (z)
``u`` / ``o``          palm roll + / - (about x)
``i`` / ``k``          palm pitch + / - (about y)
``j`` / ``l``          palm yaw + / - (about z)
``c`` / ``v``          hand closes / opens while held
``up`` / ``down``      base forward / back
``[`` / ``]``          base left / right
``,`` / ``.``          base turns left / right
====================  =================================

With ``teleop.palms="two"`` (both palms of a two-hand class, :mod:`~..bimanual_command`) the same
keys drive the palms the **palm mode** selects, and

====================  =================================
``m``                  palm mode: both -> left -> right -> both (on the press)
``z`` / ``x``          squeeze / spread: the driven palms toward / away from each other (y)
``c`` / ``v``          the driven palms' hands close / open
====================  =================================

In ``both`` the pair moves together (the left palm turns as the mirror image of the right one);
each episode starts in ``teleop.mode``.

``enter`` / ``backspace`` / ``esc`` are the episode-control keys of ``roboassist record
--source=teleop`` (:data:`EPISODE_KEYS`: save / discard and redo / stop). A key script that has run
out (``teleop.source=script``) asks to stop, so a headless recording ends with its script.

The letters ``n``, ``r``, ``q`` and the left/right arrow and Esc keys are left free: lerobot-record's
own listener uses them (next episode, re-record, stop).
"""

from __future__ import annotations

import numpy as np

from roboassist_vla.teleoperators.bimanual_command import (
    SIDES,
    BimanualEECommand,
    mode_sides,
    next_mode,
    palm_mode_command,
)
from roboassist_vla.teleoperators.ee_command import BASE_KEYS, EE_ANGULAR_KEYS, EE_LINEAR_KEYS, EECommand
from roboassist_vla.teleoperators.ee_teleop import EETeleoperator
from roboassist_vla.teleoperators.episode_control import EpisodeSignal
from roboassist_vla.teleoperators.keyboard_ee.configuration_keyboard_ee import (
    KEYBOARD_EE_TYPE,
    KeyboardEETeleopConfig,
)
from roboassist_vla.teleoperators.keyboard_ee.key_events import (
    KeyEventSource,
    PynputKeySource,
    ScriptedKeySource,
    make_key_source,
)

# key -> (command axis, direction)
KEY_BINDINGS: dict[str, tuple[str, float]] = {
    "w": ("ee.vx", 1.0), "s": ("ee.vx", -1.0),
    "a": ("ee.vy", 1.0), "d": ("ee.vy", -1.0),
    "t": ("ee.vz", 1.0), "g": ("ee.vz", -1.0),
    "u": ("ee.wx", 1.0), "o": ("ee.wx", -1.0),
    "i": ("ee.wy", 1.0), "k": ("ee.wy", -1.0),
    "j": ("ee.wz", 1.0), "l": ("ee.wz", -1.0),
    "up": ("base.vx", 1.0), "down": ("base.vx", -1.0),
    "[": ("base.vy", 1.0), "]": ("base.vy", -1.0),
    ",": ("base.wz", 1.0), ".": ("base.wz", -1.0),
}  # fmt: skip
CLOSE_KEY = "c"
OPEN_KEY = "v"
MODE_KEY = "m"
SQUEEZE_KEY = "z"
SPREAD_KEY = "x"
EPISODE_KEYS: dict[str, EpisodeSignal] = {
    "enter": EpisodeSignal.SAVE,
    "backspace": EpisodeSignal.DISCARD,
    "esc": EpisodeSignal.STOP,
}
# When several requests arrive in one poll, the strongest wins.
_SIGNAL_RANK = {EpisodeSignal.SAVE: 0, EpisodeSignal.DISCARD: 1, EpisodeSignal.STOP: 2}


class KeyboardEETeleop(EETeleoperator):
    """Keyboard end-effector teleop.

    Args:
        config: the teleoperator's config.
        events: where key events come from (default: from ``config.source``); tests pass a
            :class:`~.key_events.QueueKeySource` and press keys on it.
    """

    config_class = KeyboardEETeleopConfig
    name = KEYBOARD_EE_TYPE

    def __init__(self, config: KeyboardEETeleopConfig, events: KeyEventSource | None = None) -> None:
        super().__init__(config)
        self.config: KeyboardEETeleopConfig = config
        self.events = events if events is not None else make_key_source(config.source, config.key_script)
        self.pressed: set[str] = set()
        self.hand_closure = 0.0  # palms="one"
        self.closures = dict.fromkeys(SIDES, 0.0)  # palms="two": per hand
        self._signal: EpisodeSignal | None = None
        self._connected = False

    @property
    def is_connected(self) -> bool:
        return self._connected

    def connect(self, calibrate: bool = True) -> None:
        del calibrate
        self.events.start()
        self._connected = True

    def disconnect(self) -> None:
        self.events.stop()
        self._connected = False

    @property
    def is_live(self) -> bool:
        return isinstance(self.events, PynputKeySource)

    def start_episode(self, hand_closure: float = 0.0) -> None:
        super().start_episode(hand_closure)
        self.hand_closure = float(np.clip(hand_closure, 0.0, 1.0))
        self.closures = dict.fromkeys(SIDES, self.hand_closure)
        self.pressed.clear()
        self._signal = None

    def episode_signal(self) -> EpisodeSignal | None:
        if self._signal is None and isinstance(self.events, ScriptedKeySource) and self.events.exhausted:
            return EpisodeSignal.STOP
        return self._signal

    def read_command(self) -> EECommand:
        axes = self._read_keys()
        self.hand_closure = self._closed(self.hand_closure)
        return self._command(axes, self.hand_closure)

    def read_bimanual_command(self) -> BimanualEECommand:
        axes = self._read_keys()  # a mode key press switches the mode first
        for side in mode_sides(self.mode):
            self.closures[side] = self._closed(self.closures[side])
        one = self._command(axes, 0.0)
        squeeze = (SQUEEZE_KEY in self.pressed) - (SPREAD_KEY in self.pressed)
        return palm_mode_command(self.mode, one.linear, one.angular, self.config.linear_speed * squeeze,
                                 self.closures, one.base)  # fmt: skip

    def _command(self, axes: dict[str, float], closure: float) -> EECommand:
        cfg = self.config
        return EECommand(
            linear=tuple(cfg.linear_speed * axes[k] for k in EE_LINEAR_KEYS),  # type: ignore[arg-type]
            angular=tuple(cfg.angular_speed * axes[k] for k in EE_ANGULAR_KEYS),  # type: ignore[arg-type]
            hand_closure=closure,
            base=(cfg.base_speed * axes["base.vx"], cfg.base_speed * axes["base.vy"],
                  cfg.base_turn_speed * axes["base.wz"]),
        )  # fmt: skip

    def _read_keys(self) -> dict[str, float]:
        """Apply the events since the last read (held keys, episode requests, mode presses); the
        motion axes of the held keys, each in [-1, 1]."""
        self._signal = None
        for key, down in self.events.poll():
            if down:
                if key == MODE_KEY and key not in self.pressed:
                    self.mode = next_mode(self.mode)
                self.pressed.add(key)
                request = EPISODE_KEYS.get(key)
                if request is not None and (
                    self._signal is None or _SIGNAL_RANK[request] > _SIGNAL_RANK[self._signal]
                ):
                    self._signal = request
            else:
                self.pressed.discard(key)
        axes = dict.fromkeys((*EE_LINEAR_KEYS, *EE_ANGULAR_KEYS, *BASE_KEYS), 0.0)
        for key in self.pressed:
            if key in KEY_BINDINGS:
                axis, direction = KEY_BINDINGS[key]
                axes[axis] += direction
        return axes

    def _closed(self, closure: float) -> float:
        """``closure`` after one read of the hand keys."""
        closing = (CLOSE_KEY in self.pressed) - (OPEN_KEY in self.pressed)
        return float(np.clip(closure + closing * self.config.hand_step, 0.0, 1.0))
