"""Closest-point geometry shared by the clearance (2-D floor plane) and the geometric monitor (3-D).

A :class:`Capsule` is the set of points within ``radius`` of the segment [a, b]; it works in any
dimension (2-D footprints on the floor, 3-D body links). Distances are in metres, in whatever frame
the endpoints are given (the callers use the world frame).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from roboassist_vla.safety.exceptions import InvalidGeometryError

_EPS = 1e-12  # m²: a segment shorter than 1 µm is a point


def as_point(name: str, field: str, value: object, dim: int | None = None) -> np.ndarray:
    """Return ``value`` as a read-only finite float vector, or raise :class:`InvalidGeometryError`."""
    arr = np.array(value, dtype=float)
    if arr.ndim != 1 or (dim is not None and arr.shape[0] != dim) or not np.all(np.isfinite(arr)):
        shape = f"a finite {dim}-vector" if dim is not None else "a finite vector"
        raise InvalidGeometryError(name, field, value, shape)
    arr.flags.writeable = False
    return arr


def closest_point_on_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Closest point to ``p`` on the segment [a, b] (a == b degenerates to the point a)."""
    ab = b - a
    denom = float(ab @ ab)
    if denom < _EPS:
        return a
    t = min(max(float((p - a) @ ab) / denom, 0.0), 1.0)
    return a + t * ab


def closest_points_between_segments(
    p0: np.ndarray, p1: np.ndarray, q0: np.ndarray, q1: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Closest points (c_p on [p0, p1], c_q on [q0, q1]) of two segments.

    Minimises ‖p0 + s·u − (q0 + t·v)‖ over s, t ∈ [0, 1] (Ericson, *Real-Time Collision
    Detection*, §5.1.9): solve the unconstrained 2×2 system, clamp s, recompute t for that s and
    clamp, then recompute s for the clamped t. Parallel and degenerate segments are handled by the
    clamping branches. Segments shorter than 1 µm (squared length below ``_EPS`` = 1e-12 m²) are
    treated as points, so results are exact to within 1 µm — far below any safety margin here.
    """
    u, v, w = p1 - p0, q1 - q0, p0 - q0
    a, e, f = float(u @ u), float(v @ v), float(v @ w)
    if a < _EPS and e < _EPS:
        return p0, q0
    if a < _EPS:
        return p0, q0 + min(max(f / e, 0.0), 1.0) * v
    c = float(u @ w)
    if e < _EPS:
        return p0 + min(max(-c / a, 0.0), 1.0) * u, q0
    b = float(u @ v)
    denom = a * e - b * b
    s = min(max((b * f - c * e) / denom, 0.0), 1.0) if denom > _EPS else 0.0
    t = (b * s + f) / e
    if t < 0.0:
        t, s = 0.0, min(max(-c / a, 0.0), 1.0)
    elif t > 1.0:
        t, s = 1.0, min(max((b - c) / a, 0.0), 1.0)
    return p0 + s * u, q0 + t * v


@dataclass(frozen=True, eq=False)
class Capsule:
    """Points within ``radius`` (m) of the segment [a, b]; a == b gives a disc (2-D) or sphere (3-D)."""

    a: np.ndarray
    b: np.ndarray
    radius: float

    def __post_init__(self) -> None:
        a = as_point("Capsule", "a", self.a)
        b = as_point("Capsule", "b", self.b, dim=a.shape[0])
        if not (np.isfinite(self.radius) and self.radius >= 0):
            raise InvalidGeometryError("Capsule", "radius", self.radius, ">= 0 and finite")
        object.__setattr__(self, "a", a)
        object.__setattr__(self, "b", b)
        object.__setattr__(self, "radius", float(self.radius))

    @property
    def dim(self) -> int:
        return int(self.a.shape[0])

    def signed_distance(self, p: np.ndarray) -> float:
        """Exact signed distance (m) from point ``p`` to the capsule surface; negative inside."""
        gap = p - closest_point_on_segment(p, self.a, self.b)
        return math.sqrt(float(gap @ gap)) - self.radius

    def signed_distance_xy(self, x: float, y: float) -> float:
        """:meth:`signed_distance` of the point (x, y) for a 2-D capsule, on Python floats.

        The floor-plane clearance runs every control tick, where float arithmetic is several times
        cheaper than numpy on 2-vectors.
        """
        if self.dim != 2:
            raise InvalidGeometryError("Capsule", "dim", self.dim, "2 for a floor-plane distance")
        (ax, ay), (bx, by) = self.a.tolist(), self.b.tolist()
        ux, uy = bx - ax, by - ay
        denom = ux * ux + uy * uy
        t = 0.0 if denom < _EPS else min(max(((x - ax) * ux + (y - ay) * uy) / denom, 0.0), 1.0)
        return math.hypot(x - ax - t * ux, y - ay - t * uy) - self.radius

    def translated(self, offset: np.ndarray) -> Capsule:
        """The same capsule moved by ``offset`` (used by fault scenarios that move a body part)."""
        return Capsule(self.a + offset, self.b + offset, self.radius)


def capsule_distance(c1: Capsule, c2: Capsule) -> tuple[float, np.ndarray, np.ndarray]:
    """Signed surface distance (m) of two capsules and the closest points on their axes.

    d = ‖c_1 − c_2‖ − r_1 − r_2 with c_1, c_2 the closest points of the two axis segments; d < 0
    means the capsules overlap (the value is then the negated overlap depth along that line).
    """
    if c1.dim != c2.dim:
        raise InvalidGeometryError("Capsule", "dim", (c1.dim, c2.dim), "equal for both capsules")
    p, q = closest_points_between_segments(c1.a, c1.b, c2.a, c2.b)
    gap = p - q
    return math.sqrt(float(gap @ gap)) - c1.radius - c2.radius, p, q
