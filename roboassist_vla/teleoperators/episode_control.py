"""Episode control from a teleoperation device: the operator's save / discard / stop requests.

A recording driven by a person (``roboassist record --source=teleop``) runs one episode per scene
reset; besides the motion commands the device reports, on the poll where it happens, whether the
operator asked to

- ``SAVE``: end the episode now and keep it (like reaching the task's success or the length cap);
- ``DISCARD``: drop the episode and record the same scene (seed) again;
- ``STOP``: end the recording; every episode saved so far stays, the one in progress is dropped.

Keyboard: enter, backspace, esc (:data:`~.keyboard_ee.keyboard_ee.EPISODE_KEYS`); gamepad: start,
back, guide buttons (:class:`~.gamepad_ee.GamepadEETeleopConfig`).
"""

from __future__ import annotations

import enum


class EpisodeSignal(enum.Enum):
    SAVE = "save"
    DISCARD = "discard"
    STOP = "stop"
