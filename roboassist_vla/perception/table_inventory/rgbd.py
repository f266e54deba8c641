"""RGB and metric depth of a named camera from one render pass (CPU, Mesa llvmpipe).

``mujoco.Renderer`` renders depth in a pass of its own (with segmentation colours); reading the colour
and the depth buffers of the same ``mjr_render`` halves the cost of an RGB-D frame, so this class
drives the renderer's GL context directly (its ``_rect``, ``_scene`` and ``_mjr_context``, MuJoCo
3.x) and undoes the reverse-Z projection exactly as ``Renderer.render`` does. Depth is the distance
along the camera's viewing axis (-z of its frame), m.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from roboassist_vla.perception.table_inventory.exceptions import InventoryConfigError
from roboassist_vla.sim.rendering import CameraRenderer, RenderConfig


@dataclass(frozen=True)
class RgbdFrame:
    """One camera frame: ``rgb`` (H, W, 3) uint8, ``depth`` (H, W) float32 m, the camera's world pose
    (``pos`` (3,) m, ``mat`` (3, 3) camera-to-world rotation) and vertical field of view (deg)."""

    camera: str
    rgb: np.ndarray
    depth: np.ndarray
    pos: np.ndarray
    mat: np.ndarray
    fovy_deg: float


def camera_id(model: mujoco.MjModel, camera: str) -> int:
    """The id of ``camera``; an unknown name is one :class:`ConfigError` line naming the choices."""
    cam_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
    if cam_id < 0:
        names = [model.camera(i).name for i in range(model.ncam)]
        raise InventoryConfigError("perception.cameras", camera, f"one of {names}")
    return int(cam_id)


class RgbdRenderer:
    """RGB-D frames of ``model``'s cameras at ``cfg``'s size; also the segmentation render (labels for
    training and scoring only, never used by the detector). Close it (or use ``with``)."""

    def __init__(self, model: mujoco.MjModel, cfg: RenderConfig) -> None:
        self.model = model
        self._base = CameraRenderer(model, cfg)
        self.width, self.height = cfg.width, cfg.height
        extent = model.stat.extent
        far = np.float32(model.vis.map.zfar * extent)
        near = np.float32(model.vis.map.znear * extent)
        c = -(far + near) / (far - near)
        d = -(np.float32(2) * far * near) / (far - near)
        self._c = float(np.float32(-0.5) * c - np.float32(0.5))
        self._d = float(np.float32(-0.5) * d)

    def frame(self, data: mujoco.MjData, camera: str) -> RgbdFrame:
        cam = camera_id(self.model, camera)
        r = self._base.renderer
        r.update_scene(data, camera=cam)
        if r._gl_context:
            r._gl_context.make_current()
        rgb = np.empty((self.height, self.width, 3), np.uint8)
        raw = np.empty((self.height, self.width), np.float32)
        mujoco.mjr_render(r._rect, r._scene, r._mjr_context)
        mujoco.mjr_readPixels(rgb, raw, r._rect, r._mjr_context)
        depth = (self._d / (raw.astype(np.float64) + self._c)).astype(np.float32)
        if r._gl_context:  # EGL/OSMesa read bottom-up
            rgb, depth = rgb[::-1].copy(), depth[::-1].copy()
        return RgbdFrame(
            camera, rgb, depth, data.cam_xpos[cam].copy(), data.cam_xmat[cam].reshape(3, 3).copy(),
            float(self.model.cam_fovy[cam]),
        )  # fmt: skip

    def segmentation(self, data: mujoco.MjData, camera: str) -> np.ndarray:
        """(H, W) geom id per pixel (-1: no geom); for labels and scoring only."""
        camera_id(self.model, camera)
        seg = self._base.segmentation(data, camera)
        return np.where(seg[..., 1] == int(mujoco.mjtObj.mjOBJ_GEOM), seg[..., 0], -1)

    def close(self) -> None:
        self._base.close()

    def __enter__(self) -> RgbdRenderer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
