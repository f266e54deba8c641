"""The feature vector of a blob the object classifier reads: metric shape and colour.

Shape from the blob's points in the table frame (so the same object gives the same numbers from any
camera): height of its top and its median point above the table, the footprint's extents along its
principal axes and its area in :data:`~.blobs.CELL_M` cells, and how finely it was seen (the median
pixel footprint: a far view's sizes and colours are coarser, and the forest may learn that); colour
from the pixels' HSV (OpenCV ranges: hue 0-180, saturation and value 0-255): hue as a
saturation-weighted unit vector, mean saturation and value, the shares of blue, green, orange, white,
grey and dark pixels, and the same shares for the blob's top (its points above 75 % of its height),
where the cup's cap, the syringe's plunger and the bottle's cap are. Lengths m.
"""

from __future__ import annotations

import cv2
import numpy as np

from roboassist_vla.perception.table_inventory.blobs import CELL_M, Blob

FEATURE_NAMES: tuple[str, ...] = (
    "top_m", "median_height_m", "length_m", "width_m", "area_m2", "log_points", "pixel_m",
    "hue_cos", "hue_sin", "saturation", "value", "blue", "green", "orange", "white", "grey", "dark",
    "top_blue", "top_green", "top_orange", "top_white", "top_grey", "top_dark",
)  # fmt: skip


def _colour_shares(hsv: np.ndarray) -> list[float]:
    if len(hsv) == 0:
        return [0.0] * 6
    h, s, v = (hsv[:, k].astype(np.float32) for k in range(3))
    coloured = (s > 70) & (v > 50)
    blue = coloured & (h >= 95) & (h <= 130)
    green = coloured & (h >= 40) & (h < 95)
    orange = coloured & (h >= 5) & (h < 25)
    white = (s < 35) & (v > 215)
    grey = (s < 45) & (v > 90) & (v <= 215)
    dark = v <= 60
    return [float(m.mean()) for m in (blue, green, orange, white, grey, dark)]


def blob_features(blob: Blob, yaw: float) -> np.ndarray:
    """The :data:`FEATURE_NAMES` vector of ``blob`` on a table of heading ``yaw`` (rad)."""
    hts = blob.heights
    top = float(np.percentile(hts, 98))
    c, s = np.cos(yaw), np.sin(yaw)
    xy = blob.points[:, :2] @ np.array([[c, -s], [s, c]])
    xy = xy - xy.mean(axis=0)
    if len(xy) >= 3:
        _, vecs = np.linalg.eigh(np.cov(xy.T))
        proj = xy @ vecs[:, ::-1]
        lo, hi = np.percentile(proj, [2, 98], axis=0)
        length, width = float(hi[0] - lo[0]), float(hi[1] - lo[1])
    else:
        length = width = 0.0
    cells = len(np.unique(np.floor(xy / CELL_M).astype(np.int64), axis=0))
    hsv = cv2.cvtColor(blob.colours.reshape(-1, 1, 3), cv2.COLOR_RGB2HSV).reshape(-1, 3)
    hue = hsv[:, 0].astype(np.float32) * (np.pi / 90.0)
    sat = hsv[:, 1].astype(np.float32) / 255.0
    weight = max(float(sat.sum()), 1e-6)
    upper = hts >= 0.75 * top
    return np.array(
        [top, float(np.median(hts)), length, width, cells * CELL_M**2, float(np.log(len(hts))),
         float(np.median(blob.pixel_m)),
         float((np.cos(hue) * sat).sum() / weight), float((np.sin(hue) * sat).sum() / weight),
         float(sat.mean()), float(hsv[:, 2].mean() / 255.0),
         *_colour_shares(hsv), *_colour_shares(hsv[upper])],
        dtype=np.float32,
    )  # fmt: skip
