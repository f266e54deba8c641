"""Typed errors of the simulation layer; each builds a one-line message naming the bad thing."""

from __future__ import annotations

from roboassist_vla.errors import AssetFileError, FieldValueError


class SimError(Exception):
    """Base class of the errors raised by :mod:`roboassist_vla.sim`."""


class AssetError(SimError, AssetFileError):
    """A model asset (MJCF, mesh) is missing, corrupt or unusable (``path``, ``reason``)."""


class ConfigError(SimError, FieldValueError):
    """A configuration field has a value the simulator cannot use (``field``, ``value``)."""


class RenderBackendError(SimError):
    """No offscreen OpenGL backend (EGL, OSMesa) could create a context."""
