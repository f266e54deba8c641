"""MuJoCo's passive viewer for a teleoperated simulation, when a display exists."""

from __future__ import annotations

import logging
from typing import Any

import mujoco

from roboassist_vla.teleoperators.display import has_display

logger = logging.getLogger(__name__)


def open_passive_viewer(model: mujoco.MjModel, data: mujoco.MjData) -> Any | None:
    """A running passive viewer (call ``.sync()`` after each step), or None when headless."""
    if not has_display():
        logger.warning("robot.viewer=true but no display (DISPLAY/WAYLAND_DISPLAY unset): viewer off")
        return None
    import mujoco.viewer  # imports a GUI backend: only when a display exists

    return mujoco.viewer.launch_passive(model, data, show_left_ui=False, show_right_ui=False)
