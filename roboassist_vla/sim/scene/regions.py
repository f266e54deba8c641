"""Floor-plane regions of the operating room: the protected operating region Ω_op, the handover
zone and the handover corridor.

The shapes are the safety layer's own (:mod:`roboassist_vla.safety.clearance`: :class:`Disc`,
:class:`OrientedBox`, :class:`ProtectedRegion`), so the scene, the task predicates and L1 read one
definition of d(x): world floor plane (x, y) in metres, d > 0 outside, d <= 0 on the boundary or
inside. The helpers here evaluate them on arrays of points, (..., 2) or (..., 3) (z is ignored).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from roboassist_vla.safety.clearance import Disc, OrientedBox, ProtectedRegion

Shape = Disc | OrientedBox

__all__ = ["Disc", "HandoverZone", "OrientedBox", "ProtectedRegion", "Shape", "inside", "signed_distances"]


def signed_distances(region: ProtectedRegion | Shape, points: np.ndarray) -> np.ndarray:
    """d(x) of each point (m), shape ``points.shape[:-1]``."""
    flat = np.asarray(points, float).reshape(-1, np.shape(points)[-1])[:, :2]
    if isinstance(region, ProtectedRegion):
        values = [region.clearance(p) for p in flat]
    else:
        values = [region.signed_distance(p) for p in flat]
    return np.asarray(values, float).reshape(np.shape(points)[:-1])


def inside(region: ProtectedRegion | Shape, points: np.ndarray) -> np.ndarray:
    """Whether each point is in the region or on its boundary (d <= 0, where L1 stops)."""
    return signed_distances(region, points) <= 0.0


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
    corridor: OrientedBox

    def contains(self, points: np.ndarray) -> np.ndarray:
        """Whether (..., 3) world points are inside the zone's box."""
        p = np.asarray(points, float)
        footprint = OrientedBox(np.asarray(self.center[:2]), np.asarray(self.half_extents[:2]), self.yaw)
        in_height = np.abs(p[..., 2] - self.center[2]) <= self.half_extents[2]
        return inside(footprint, p) & in_height
