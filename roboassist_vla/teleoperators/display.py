"""Whether a desktop display exists (for pynput key capture and MuJoCo's viewer)."""

from __future__ import annotations

import os
import platform


def has_display() -> bool:
    """Linux: an X11 or Wayland display is set; macOS / Windows: assumed."""
    if platform.system() == "Linux":
        return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    return True
