"""Shortest collision-free planar path for the base among convex footprints (tables, protected regions).

Obstacles are convex polygons in the world plane (a table's footprint, the surgeon's protected
region as a polygonised disc). Each is grown by the robot's clearance radius; the path is the
shortest one in the visibility graph of the grown polygons' corners (exact for polygons), pushed a
little further out (``corner_margin``) so that legs that run along a grown edge do not graze it.
The result is the list of intermediate waypoints for :func:`roboassist_vla.control.navigation.go_to`.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from roboassist_vla.control.exceptions import ControlConfigError


@dataclass(frozen=True)
class Footprint:
    """A convex obstacle footprint: its corners (x, y) in the world, m, counter-clockwise."""

    corners: tuple[tuple[float, float], ...]

    def __post_init__(self) -> None:
        pts = np.asarray(self.corners, dtype=float)
        if pts.ndim != 2 or pts.shape[0] < 3 or pts.shape[1] != 2:
            raise ControlConfigError("Footprint.corners", self.corners, "at least 3 (x, y) corners")
        if _signed_area(pts) <= 0.0:
            raise ControlConfigError("Footprint.corners", self.corners, "counter-clockwise, non-degenerate")

    @classmethod
    def rectangle(cls, x: float, y: float, half_x: float, half_y: float, yaw: float = 0.0) -> Footprint:
        """A rectangle centred at (x, y) with half extents along its own axes, turned by ``yaw``."""
        c, s = math.cos(yaw), math.sin(yaw)
        local = ((half_x, half_y), (-half_x, half_y), (-half_x, -half_y), (half_x, -half_y))
        return cls(tuple((x + c * u - s * v, y + s * u + c * v) for u, v in local))

    @classmethod
    def disc(cls, x: float, y: float, radius: float, sides: int = 12) -> Footprint:
        """A polygon circumscribing the disc (so it covers the whole disc)."""
        r = radius / math.cos(math.pi / sides)
        angles = [2.0 * math.pi * k / sides for k in range(sides)]
        return cls(tuple((x + r * math.cos(a), y + r * math.sin(a)) for a in angles))

    def grown(self, distance: float, sides_per_corner: int = 3) -> np.ndarray:
        """Corners of the footprint grown by ``distance`` (rounded corners, circumscribed), (n, 2)."""
        pts = np.asarray(self.corners, dtype=float)
        out = []
        n = len(pts)
        for i in range(n):
            prev, here, nxt = pts[i - 1], pts[i], pts[(i + 1) % n]
            a0 = math.atan2(*(_outward(prev, here)[::-1]))
            a1 = math.atan2(*(_outward(here, nxt)[::-1]))
            sweep = (a1 - a0) % (2 * math.pi)
            steps = max(1, sides_per_corner)
            # Circumscribe the rounded corner so the polygon contains the true grown shape.
            r = distance / math.cos(sweep / (2 * steps))
            for k in range(steps + 1):
                angle = a0 + sweep * k / steps
                out.append(here + r * np.array([math.cos(angle), math.sin(angle)]))
        return np.asarray(out)


def _signed_area(pts: np.ndarray) -> float:
    x, y = pts[:, 0], pts[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def _outward(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Outward unit normal of the counter-clockwise edge a -> b."""
    d = b - a
    return np.array([d[1], -d[0]]) / float(np.linalg.norm(d))


def _inside(point: np.ndarray, polygon: np.ndarray, eps: float = 1e-9) -> bool:
    """Strictly inside a convex counter-clockwise polygon."""
    edges = np.roll(polygon, -1, axis=0) - polygon
    rel = point - polygon
    return bool(np.all(edges[:, 0] * rel[:, 1] - edges[:, 1] * rel[:, 0] > eps))


def _segment_hits(a: np.ndarray, b: np.ndarray, polygon: np.ndarray) -> bool:
    """The open segment a-b passes through the interior of the convex polygon (Cyrus-Beck clipping)."""
    t0, t1 = 0.0, 1.0
    d = b - a
    n = len(polygon)
    for i in range(n):
        p, q = polygon[i], polygon[(i + 1) % n]
        normal = _outward(p, q)
        denom, num = float(normal @ d), float(normal @ (p - a))
        if abs(denom) < 1e-12:
            if num < 1e-9:  # parallel and outside (or on) this edge
                return False
            continue
        t = num / denom
        if denom > 0:
            t1 = min(t1, t)
        else:
            t0 = max(t0, t)
        if t1 - t0 <= 1e-9:
            return False
    return True


@dataclass
class PathPlannerConfig:
    """Robot clearance radius (m) and the extra margin of the waypoints past the grown corners (m)."""

    clearance: float = 0.35
    corner_margin: float = 0.05

    def __post_init__(self) -> None:
        if not self.clearance > 0.0 or not self.corner_margin >= 0.0:
            raise ControlConfigError(
                "path_planner", (self.clearance, self.corner_margin), "clearance > 0, margin >= 0"
            )


def plan_path(
    start: Sequence[float],
    goal: Sequence[float],
    obstacles: Sequence[Footprint],
    cfg: PathPlannerConfig | None = None,
) -> list[tuple[float, float]]:
    """Waypoints (x, y) between ``start`` and ``goal`` (both excluded) of the shortest clear path.

    Raises:
        ControlConfigError: the start or goal lies inside a grown obstacle, or no path exists.
    """
    cfg = cfg or PathPlannerConfig()
    blocked = [f.grown(cfg.clearance) for f in obstacles]
    nodes = [np.asarray(start[:2], dtype=float), np.asarray(goal[:2], dtype=float)]
    for name, point in (("start", nodes[0]), ("goal", nodes[1])):
        if any(_inside(point, poly) for poly in blocked):
            raise ControlConfigError(
                f"plan_path.{name}", tuple(point), "a point clear of every grown obstacle"
            )
    for footprint in obstacles:
        for corner in footprint.grown(cfg.clearance + cfg.corner_margin):
            if not any(_inside(corner, poly) for poly in blocked):
                nodes.append(corner)

    def clear(i: int, j: int) -> bool:
        return not any(_segment_hits(nodes[i], nodes[j], poly) for poly in blocked)

    # Dijkstra over the visibility graph, edges checked lazily.
    best = {0: 0.0}
    parent: dict[int, int] = {}
    queue = [(0.0, 0)]
    done: set[int] = set()
    while queue:
        cost, i = heapq.heappop(queue)
        if i in done:
            continue
        done.add(i)
        if i == 1:
            break
        for j in range(len(nodes)):
            if j in done or not clear(i, j):
                continue
            new = cost + float(np.linalg.norm(nodes[j] - nodes[i]))
            if new < best.get(j, math.inf):
                best[j], parent[j] = new, i
                heapq.heappush(queue, (new, j))
    if 1 not in done:
        raise ControlConfigError(
            "plan_path.goal", tuple(goal), "reachable from the start around the obstacles"
        )
    path, node = [], parent.get(1, 0)
    while node != 0:
        path.append((float(nodes[node][0]), float(nodes[node][1])))
        node = parent[node]
    return path[::-1]
