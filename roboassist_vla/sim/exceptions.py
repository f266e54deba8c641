"""Typed errors of the simulation layer; each builds a one-line message naming the bad thing."""

from __future__ import annotations

from roboassist_vla.errors import AssetFileError, FieldValueError


class SimError(Exception):
    """Base class of the errors raised by :mod:`roboassist_vla.sim`."""


class AssetError(SimError, AssetFileError):
    """A model asset (MJCF, mesh) is missing, corrupt or unusable (``path``, ``reason``)."""


class ConfigError(SimError, FieldValueError):
    """A configuration field has a value the simulator cannot use (``field``, ``value``)."""


class PlacementError(ConfigError):
    """The scene sampler found no free spot for ``obj`` on its table within its tries."""

    def __init__(self, objects: list[str], table: str, obj: str) -> None:
        self.obj = obj
        super().__init__("objects", objects, f"a set that fits on {table} (placing {obj})")


class RenderBackendError(SimError):
    """No offscreen OpenGL backend (EGL, OSMesa) could create a context."""


class InvalidSceneError(SimError):
    """No valid scene (:mod:`roboassist_vla.sim.scene.scene_validity`) within the sampler's tries:
    ``obj`` is the object of the most frequent problem, ``problem`` that problem's last instance."""

    def __init__(self, obj: str, problem: str, count: int, tries: int) -> None:
        self.obj = obj
        self.problem = problem
        super().__init__(f"no valid scene in {tries} tries: {problem} (in {count} of them)")
