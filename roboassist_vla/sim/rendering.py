"""Offscreen camera rendering on the CPU (Mesa llvmpipe through EGL or OSMesa).

llvmpipe is geometry- and fill-bound, so the defaults turn off what costs most and shows least:
shadows, reflections and multisample anti-aliasing. Each is configurable. A renderer owns a GL
context; close it explicitly (or use it as a context manager): EGL prints errors when a context is
left to the garbage collector at interpreter exit.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import mujoco
import numpy as np

from roboassist_vla.sim.exceptions import ConfigError, RenderBackendError

# Nominal stream of every camera in the paper: 640x480 @ 30 fps.
NOMINAL_WIDTH = 640
NOMINAL_HEIGHT = 480
NOMINAL_FPS = 30


@dataclass
class RenderConfig:
    """Image size in pixels and the costly visual effects (off by default for CPU speed)."""

    width: int = NOMINAL_WIDTH
    height: int = NOMINAL_HEIGHT
    shadows: bool = False
    reflections: bool = False
    offsamples: int = 0  # multisample anti-aliasing samples; MuJoCo's own default is 4
    skybox: bool = True
    # Tessellation of capsules/cylinders/spheres (MuJoCo's defaults are 28 slices, 16 stacks):
    # fingers are capsules a few pixels wide, where 12 x 6 looks the same and draws ~6x fewer triangles.
    primitive_slices: int = 12
    primitive_stacks: int = 6

    def __post_init__(self) -> None:
        for name in ("width", "height"):
            value = getattr(self, name)
            if not (isinstance(value, int) and 8 <= value <= 4096):
                raise ConfigError(f"render.{name}", value, "an integer in [8, 4096] pixels")
        if self.offsamples < 0:
            raise ConfigError("render.offsamples", self.offsamples, "a non-negative integer")
        if self.primitive_slices < 3 or self.primitive_stacks < 1:
            raise ConfigError(
                "render.primitive_slices",
                (self.primitive_slices, self.primitive_stacks),
                "slices >= 3, stacks >= 1",
            )


def prepare_model_for_rendering(model: mujoco.MjModel, cfg: RenderConfig) -> None:
    """Set the model-side render options; must run before a renderer is created for ``model``."""
    model.vis.quality.offsamples = cfg.offsamples
    model.vis.quality.numslices = cfg.primitive_slices
    model.vis.quality.numstacks = cfg.primitive_stacks
    model.vis.global_.offwidth = max(model.vis.global_.offwidth, cfg.width)
    model.vis.global_.offheight = max(model.vis.global_.offheight, cfg.height)


def _check_headless_backend() -> None:
    """Fail with one line, not a GLFW traceback, when no offscreen backend is in force."""
    from roboassist_vla.sim import GL_BACKEND

    if GL_BACKEND in (None, "glfw") and not os.environ.get("DISPLAY"):
        raise RenderBackendError(
            "no offscreen GL backend in force: import roboassist_vla.sim before mujoco, "
            "or set MUJOCO_GL=egl (or osmesa)"
        )


class CameraRenderer:
    """Renders RGB (and segmentation) images of named cameras of one model.

    Example::

        with CameraRenderer(model, RenderConfig(224, 224)) as renderer:
            rgb = renderer.rgb(data, "head")       # (224, 224, 3) uint8
    """

    def __init__(self, model: mujoco.MjModel, cfg: RenderConfig | None = None) -> None:
        self.cfg = cfg or RenderConfig()
        self.model = model
        _check_headless_backend()
        prepare_model_for_rendering(model, self.cfg)
        self._renderer: mujoco.Renderer | None = mujoco.Renderer(model, self.cfg.height, self.cfg.width)
        flags = self._renderer.scene.flags
        flags[mujoco.mjtRndFlag.mjRND_SHADOW] = self.cfg.shadows
        flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = self.cfg.reflections
        flags[mujoco.mjtRndFlag.mjRND_SKYBOX] = self.cfg.skybox

    def _camera_id(self, camera: str) -> int:
        cam_id = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
        if cam_id < 0:
            names = [self.model.camera(i).name for i in range(self.model.ncam)]
            raise ConfigError("camera", camera, f"one of {names}")
        return cam_id

    @property
    def renderer(self) -> mujoco.Renderer:
        if self._renderer is None:
            raise RuntimeError("CameraRenderer is closed")
        return self._renderer

    def _update(self, data: mujoco.MjData, camera: str) -> None:
        r = self.renderer
        r.update_scene(data, camera=self._camera_id(camera))
        # update_scene resets nothing of the flags, but re-assert them: cheap and explicit.
        r.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = self.cfg.shadows
        r.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = self.cfg.reflections

    def rgb(self, data: mujoco.MjData, camera: str) -> np.ndarray:
        """An (height, width, 3) uint8 RGB image from ``camera``."""
        self._update(data, camera)
        return self.renderer.render().copy()

    def segmentation(self, data: mujoco.MjData, camera: str) -> np.ndarray:
        """(height, width, 2) int32: per pixel the object id and object type (-1 for background)."""
        r = self.renderer
        r.enable_segmentation_rendering()
        try:
            self._update(data, camera)
            return r.render().copy()
        finally:
            r.disable_segmentation_rendering()

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __enter__(self) -> CameraRenderer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
