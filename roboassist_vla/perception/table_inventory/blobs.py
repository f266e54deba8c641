"""Object candidates on table tops from RGB-D frames: depth points above a top, clustered on its plane.

Every frame's pixels whose depth puts them at table-top heights (:mod:`.camera_model`), thinned
where a near camera's pixels are much finer than a cell (:data:`FINEST_PIXEL_M`), are back-projected
to world points; a point is a candidate when it lies over the top (:data:`EDGE_MARGIN_M` inside its
edges), between :data:`MIN_HEIGHT_M` and :data:`MAX_HEIGHT_M` above it, and off the robot
(:mod:`.self_filter`, tested per :data:`CELL_M` voxel). The candidates of all frames are binned into
one height map per table (:data:`CELL_M` cells in the table frame, each cell the highest point in
it, gaps of one cell closed); a pixel seen from far covers more of the top than a cell, so its
height is spread over the cells of its footprint (a far camera's sparse points of one object stay
one blob). Neighbouring cells belong to the same blob unless their heights differ by more than
:func:`height_step_tolerance` (objects that touch but stand at different heights, a cup beside a
gauze stack, stay apart). World frame, m.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import cv2
import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from roboassist_vla.perception.table_inventory.camera_model import back_project, focal_px, world_heights
from roboassist_vla.perception.table_inventory.rgbd import RgbdFrame
from roboassist_vla.perception.table_inventory.table_map import TableTop

MIN_HEIGHT_M = 0.004  # the flattest class (the closed instrument) stands 8 mm
MAX_HEIGHT_M = 0.30
EDGE_MARGIN_M = 0.005
CELL_M = 0.01
MIN_POINTS = 4
MAX_SPREAD_CELLS = 2  # a pixel's footprint spreads over at most this many cells each side
# A near camera's pixels finer than this are thinned to every k-th row and column: a 1 cm cell needs
# no more, and the points (and the cost) grow with the square of the resolution.
FINEST_PIXEL_M = 0.004
FRAGMENT_CELLS = 8  # a component this small that touches a bigger one is part of it (a side face)
RobotMask = Callable[[np.ndarray], np.ndarray]


def height_step_tolerance(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Largest height difference (m) between neighbouring cells of one object: 1.5 cm, or 35 % of the
    taller (a bottle's neck on its shoulder)."""
    return np.maximum(0.015, 0.35 * np.maximum(a, b))


@dataclass(frozen=True)
class Blob:
    """One candidate object on ``table``: its points (N, 3) m, their heights above the top (N,) m,
    colours (N, 3) uint8, pixel footprints (N,) m (depth / focal length) and where they came from
    (frame index, row, column per point)."""

    table: str
    points: np.ndarray
    heights: np.ndarray
    colours: np.ndarray
    pixel_m: np.ndarray
    source: np.ndarray  # (N, 3) int: frame, row, col

    @property
    def centroid(self) -> np.ndarray:
        """The blob's position: the centre of its footprint's bounding box in the table plane (xy) at its
        median height (z), world m."""
        lo, hi = np.percentile(self.points[:, :2], [2, 98], axis=0)
        return np.array([*((lo + hi) / 2.0), float(np.median(self.points[:, 2]))])


def candidate_points(
    frames: Sequence[RgbdFrame], tables: Sequence[TableTop], robot_mask: RobotMask | None = None
) -> dict[str, tuple[np.ndarray, ...]]:
    """Per table: (points, heights, colours, pixel_m, source) of the frames' pixels over its top, off
    the robot."""
    out: dict[str, list] = {t.name: [] for t in tables}
    lo = min(t.top_z for t in tables) + MIN_HEIGHT_M
    hi = max(t.top_z for t in tables) + MAX_HEIGHT_M
    for k, frame in enumerate(frames):
        z = world_heights(frame)
        rows, cols = np.nonzero((z > lo) & (z < hi))
        focal = focal_px(frame.fovy_deg, frame.depth.shape[0])
        if len(rows):
            stride = int(np.clip(FINEST_PIXEL_M * focal / np.median(frame.depth[rows, cols]), 1, 4))
            keep = (rows % stride == 0) & (cols % stride == 0)
            rows, cols = rows[keep], cols[keep]
        pts = back_project(frame, rows, cols)
        pixel = frame.depth[rows, cols] / focal
        for table in tables:
            height = pts[:, 2] - table.top_z
            on = (height > MIN_HEIGHT_M) & (height < MAX_HEIGHT_M)
            on[on] = table.contains(pts[on, :2], EDGE_MARGIN_M)
            if on.any():
                src = np.stack([np.full(int(on.sum()), k), rows[on], cols[on]], axis=1)
                out[table.name].append((pts[on], height[on], frame.rgb[rows[on], cols[on]], pixel[on], src))
    merged = {}
    for name, parts in out.items():
        if not parts:
            continue
        pts, hts, rgb, pix, src = (np.concatenate(x) for x in zip(*parts, strict=True))
        if robot_mask is not None:
            voxel = np.floor(pts / CELL_M).astype(np.int64) + 2**20  # non-negative within +-10 km
            keys, inverse = np.unique(
                (voxel[:, 0] << 42) | (voxel[:, 1] << 21) | voxel[:, 2], return_inverse=True
            )
            centres = np.stack([keys >> 42, (keys >> 21) & (2**21 - 1), keys & (2**21 - 1)], axis=1)
            off = ~robot_mask((centres - 2**20 + 0.5) * CELL_M)[inverse]
            pts, hts, rgb, pix, src = pts[off], hts[off], rgb[off], pix[off], src[off]
        if len(pts):
            merged[name] = (pts, hts, rgb, pix, src)
    return merged


def _components(occupied: np.ndarray, height: np.ndarray) -> np.ndarray:
    """Labels (-1: empty) of the occupied cells, neighbours joined unless their heights step apart."""
    ny, nx = occupied.shape
    index = np.full(occupied.shape, -1, np.int64)
    index[occupied] = np.arange(int(occupied.sum()))
    rows, cols = [], []
    for dy, dx in ((0, 1), (1, 0), (1, 1), (1, -1)):
        a = index[max(0, -dy) : ny - max(0, dy), max(0, -dx) : nx - max(0, dx)]
        b = index[max(0, dy) : ny + min(0, dy) or None, max(0, dx) : nx + min(0, dx) or None]
        ha = height[max(0, -dy) : ny - max(0, dy), max(0, -dx) : nx - max(0, dx)]
        hb = height[max(0, dy) : ny + min(0, dy) or None, max(0, dx) : nx + min(0, dx) or None]
        join = (a >= 0) & (b >= 0) & (np.abs(ha - hb) <= height_step_tolerance(ha, hb))
        rows.append(a[join])
        cols.append(b[join])
    n = int(occupied.sum())
    graph = coo_matrix(
        (np.ones(sum(len(r) for r in rows)), (np.concatenate(rows), np.concatenate(cols))), (n, n)
    )
    _, labels = connected_components(graph, directed=False)
    out = np.full(occupied.shape, -1, np.int64)
    out[occupied] = labels
    return out


def _absorb_fragments(labels: np.ndarray) -> np.ndarray:
    """Relabel each component of fewer than :data:`FRAGMENT_CELLS` cells that touches a bigger one as it."""
    sizes = np.bincount(labels[labels >= 0].ravel())
    out = labels.copy()
    padded = np.pad(labels, 1, constant_values=-1)
    for lab in np.flatnonzero(sizes < FRAGMENT_CELLS):
        ys, xs = np.nonzero(labels == lab)
        near = np.concatenate([padded[ys + 1 + dy, xs + 1 + dx] for dy in (-1, 0, 1) for dx in (-1, 0, 1)])
        near = near[(near >= 0) & (near != lab)]
        near = near[sizes[near] > sizes[lab]]
        if near.size:
            out[labels == lab] = np.bincount(near).argmax()
    return out


def find_blobs(
    frames: Sequence[RgbdFrame], tables: Sequence[TableTop], robot_mask: RobotMask | None = None
) -> list[Blob]:
    """The blobs of ``frames`` on ``tables`` (see the module docstring)."""
    by_name = {t.name: t for t in tables}
    blobs: list[Blob] = []
    for name, (pts, hts, rgb, pix, src) in candidate_points(frames, tables, robot_mask).items():
        table = by_name[name]
        local = table.to_local(pts[:, :2])
        nx, ny = (int(np.ceil(2 * h / CELL_M)) + 1 for h in table.half)
        ix = np.clip(((local[:, 0] + table.half[0]) / CELL_M).astype(int), 0, nx - 1)
        iy = np.clip(((local[:, 1] + table.half[1]) / CELL_M).astype(int), 0, ny - 1)
        height = np.zeros((ny, nx), np.float32)
        spread = np.clip(np.round((pix / CELL_M - 1.0) / 2.0), 0, MAX_SPREAD_CELLS).astype(int)
        for r in np.unique(spread):
            sel = spread == r
            layer = np.zeros((ny, nx), np.float32)
            np.maximum.at(layer, (iy[sel], ix[sel]), hts[sel].astype(np.float32))
            if r > 0:
                layer = cv2.dilate(layer, np.ones((2 * r + 1, 2 * r + 1), np.uint8))
            np.maximum(height, layer, out=height)
        seen = height > 0
        closed = cv2.morphologyEx(seen.astype(np.uint8), cv2.MORPH_CLOSE, np.ones((3, 3), np.uint8)) > 0
        filled = np.where(seen, height, cv2.dilate(height, np.ones((3, 3), np.uint8)))
        labels = _absorb_fragments(_components(closed | seen, filled))
        point_label = labels[iy, ix]
        order = np.argsort(point_label, kind="stable")
        bounds = np.searchsorted(point_label[order], np.arange(point_label.max() + 2))
        for lab in range(point_label.max() + 1):
            sel = order[bounds[lab] : bounds[lab + 1]]
            if len(sel) >= MIN_POINTS:
                blobs.append(Blob(name, pts[sel], hts[sel], rgb[sel], pix[sel], src[sel]))
    return blobs
