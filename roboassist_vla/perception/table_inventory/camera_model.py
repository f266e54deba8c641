"""The pinhole model of a MuJoCo camera: pixels + depth -> world points, and world -> pixels.

Intrinsics from the vertical field of view (square pixels, principal point at the image centre, as
MuJoCo renders); extrinsics from ``data.cam_xpos`` / ``data.cam_xmat`` (the camera looks along its
frame's -z, image up is +y). Pixel (u, v): column and row of the pixel centre, row 0 at the top.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from functools import lru_cache

import numpy as np

from roboassist_vla.perception.table_inventory.rgbd import RgbdFrame


def focal_px(fovy_deg: float, height: int) -> float:
    """Focal length in pixels of a camera ``height`` pixels tall with vertical field of view ``fovy_deg``."""
    return 0.5 * height / math.tan(math.radians(fovy_deg) / 2.0)


@lru_cache(maxsize=16)
def _image_coords(height: int, width: int, fovy_deg: float) -> tuple[np.ndarray, np.ndarray]:
    f = focal_px(fovy_deg, height)
    u = (np.arange(width, dtype=np.float32) + 0.5 - width / 2.0) / f
    v = -(np.arange(height, dtype=np.float32) + 0.5 - height / 2.0) / f
    return u, v


def world_heights(frame: RgbdFrame) -> np.ndarray:
    """(H, W) world z (m) of every pixel of ``frame``."""
    u, v = _image_coords(*frame.depth.shape, frame.fovy_deg)
    m = frame.mat.astype(np.float32)
    return frame.pos[2] + frame.depth * (u[None, :] * m[2, 0] + v[:, None] * m[2, 1] - m[2, 2])


def back_project(frame: RgbdFrame, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """World points (N, 3) m of the pixels ``rows``/``cols`` of ``frame`` at their depth."""
    u, v = _image_coords(*frame.depth.shape, frame.fovy_deg)
    d = frame.depth[rows, cols].astype(np.float64)
    cam = np.stack([u[cols] * d, v[rows] * d, -d], axis=1)
    return cam @ frame.mat.T + frame.pos


def project(frame: RgbdFrame, points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(cols, rows, depth) of world ``points`` (N, 3) in ``frame`` (float pixels; depth m along the
    viewing axis, <= 0 behind the camera)."""
    h, w = frame.depth.shape
    f = focal_px(frame.fovy_deg, h)
    cam = (np.asarray(points, float) - frame.pos) @ frame.mat
    depth = -cam[:, 2]
    safe = np.where(depth > 1e-6, depth, np.nan)
    cols = cam[:, 0] / safe * f + w / 2.0 - 0.5
    rows = -cam[:, 1] / safe * f + h / 2.0 - 0.5
    return cols, rows, depth


def clearly_in_view(
    frames: Sequence[RgbdFrame],
    point: np.ndarray,
    max_pixel_m: float = 0.008,
    occlusion_m: float = 0.04,
    margin_px: int = 4,
) -> bool:
    """Whether some frame views the world ``point`` (3,) clearly: inside the image by ``margin_px``,
    its pixels no coarser than ``max_pixel_m`` there (a far view misses thin objects), and nothing
    nearer than ``occlusion_m`` in front of it (the robot's hand, another object)."""
    p = np.asarray(point, float)[None]
    for frame in frames:
        cols, rows, depth = project(frame, p)
        h, w = frame.depth.shape
        c, r, d = float(cols[0]), float(rows[0]), float(depth[0])
        if not (d > 0 and margin_px <= c < w - margin_px and margin_px <= r < h - margin_px):
            continue
        if d / focal_px(frame.fovy_deg, h) > max_pixel_m:
            continue
        if frame.depth[int(r), int(c)] >= d - occlusion_m:
            return True
    return False
