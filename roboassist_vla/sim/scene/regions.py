"""Floor-plane regions of the operating room: the protected operating region Ω_op, the handover
zone and the handover corridor.

Ω_op is a union of simple 2-D shapes on the floor plane (world x, y in metres): the operating table's
footprint grown by a margin and a disc around the surgeon. Its signed distance d(x) is > 0 outside,
0 on the boundary and < 0 inside; outside it is the exact Euclidean distance to the region (the
minimum over the shapes' exact distances), inside it is a lower bound of the depth, which is all
the safety layers need (they act on the sign and on d outside). Every query is vectorised: points
are (..., 2) or (..., 3) arrays (a z coordinate is ignored).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def _xy(points: np.ndarray | tuple[float, ...] | list[float]) -> np.ndarray:
    return np.asarray(points, float)[..., :2]


@dataclass(frozen=True)
class Disc:
    """All floor points within ``radius`` (m) of ``center`` (x, y)."""

    center: tuple[float, float]
    radius: float

    def signed_distance(self, points: np.ndarray) -> np.ndarray:
        return np.linalg.norm(_xy(points) - np.asarray(self.center), axis=-1) - self.radius


@dataclass(frozen=True)
class Rectangle:
    """An oriented rectangle on the floor: ``center`` (x, y), ``half_extents`` along its own axes (m),
    its x axis turned ``yaw`` (rad) from world +x."""

    center: tuple[float, float]
    half_extents: tuple[float, float]
    yaw: float = 0.0

    def to_local(self, points: np.ndarray) -> np.ndarray:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        rel = _xy(points) - np.asarray(self.center)
        return np.stack([c * rel[..., 0] + s * rel[..., 1], -s * rel[..., 0] + c * rel[..., 1]], axis=-1)

    def signed_distance(self, points: np.ndarray) -> np.ndarray:
        # The exact box SDF: outside, the length of the positive excess; inside, minus the depth.
        q = np.abs(self.to_local(points)) - np.asarray(self.half_extents)
        outside = np.linalg.norm(np.maximum(q, 0.0), axis=-1)
        inside = np.minimum(np.max(q, axis=-1), 0.0)
        return outside + inside

    def contains(self, points: np.ndarray) -> np.ndarray:
        return self.signed_distance(points) <= 0.0


Shape = Disc | Rectangle


@dataclass(frozen=True)
class ProtectedRegion:
    """Ω_op: the union of ``shapes``; :meth:`signed_distance` is the d(x) of the paper."""

    shapes: tuple[Shape, ...]

    def signed_distance(self, points: np.ndarray) -> np.ndarray:
        """d(x) for (..., 2|3) points, m: > 0 outside, < 0 inside (min over the union's shapes)."""
        return np.min(np.stack([s.signed_distance(points) for s in self.shapes]), axis=0)

    def contains(self, points: np.ndarray) -> np.ndarray:
        return self.signed_distance(points) < 0.0


@dataclass(frozen=True)
class HandoverZone:
    """Where objects change hands: a box around the surgeon's extended receiving hand, and the
    corridor on the floor through which the robot's arm may enter Ω_op to reach it.

    Attributes:
        center: (x, y, z) of the box centre, m (world frame).
        half_extents: (x, y, z) half sizes along the zone's axes, m.
        yaw: rotation of the zone's x axis (pointing from the surgeon toward the robot) from world +x.
        corridor: the floor rectangle inside which robot points may be in Ω_op.
    """

    center: tuple[float, float, float]
    half_extents: tuple[float, float, float]
    yaw: float
    corridor: Rectangle

    def contains(self, points: np.ndarray) -> np.ndarray:
        """Whether (..., 3) world points are inside the zone's box."""
        p = np.asarray(points, float)
        footprint = Rectangle(self.center[:2], self.half_extents[:2], self.yaw)
        in_plane = footprint.contains(p)
        in_height = np.abs(p[..., 2] - self.center[2]) <= self.half_extents[2]
        return in_plane & in_height
