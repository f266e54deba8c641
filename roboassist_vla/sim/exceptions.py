"""Typed errors of the simulation layer; each builds a one-line message naming the bad thing."""

from __future__ import annotations

from pathlib import Path


class SimError(Exception):
    """Base class of the errors raised by :mod:`roboassist_vla.sim`."""


class AssetError(SimError):
    """A model asset (MJCF, mesh) is missing, corrupt or unusable.

    Attributes:
        path: the file at fault.
        reason: what is wrong with it, in a few words.
    """

    def __init__(self, path: Path | str, reason: str) -> None:
        self.path = Path(path)
        self.reason = reason
        super().__init__(f"asset {self.path}: {reason}")


class ConfigError(SimError):
    """A configuration field has a value the simulator cannot use; the message names the field."""

    def __init__(self, field: str, value: object, expected: str) -> None:
        self.field = field
        self.value = value
        super().__init__(f"{field}={value!r}: expected {expected}")


class RenderBackendError(SimError):
    """No offscreen OpenGL backend (EGL, OSMesa) could create a context."""
