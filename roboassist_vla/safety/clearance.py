"""Signed clearance d to the boundary of the protected operating region Ω_op (L1 input).

Frame: the world floor plane, coordinates (x, y) in metres. Ω_op is a union of simple shapes the
scene builds around the operating table and the surgeon: :class:`Disc`, :class:`OrientedBox`, and
2-D :class:`~roboassist_vla.safety.geometry.Capsule` (e.g. a surgeon's footprint swept along the
table edge). The navigation reference is the robot's pelvis projected onto the floor.

Convention (paper, eq. navigation_safety): d > 0 outside Ω_op, d ≤ 0 on the boundary or inside.
For a union, d(p) = min_i d_i(p): exact outside (the nearest boundary point of the union is the
nearest boundary point of some shape), and of the correct sign inside, where it may underestimate
the penetration depth of overlapping shapes — which L1 never uses, since every d ≤ 0 stops.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from roboassist_vla.safety.exceptions import InvalidGeometryError, InvalidSignalError
from roboassist_vla.safety.geometry import Capsule, as_point


@dataclass(frozen=True, eq=False)
class Disc:
    """Disc of ``radius`` (m) around ``center`` (x, y) in the world floor plane."""

    center: np.ndarray
    radius: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", as_point("Disc", "center", self.center, dim=2))
        if not (math.isfinite(self.radius) and self.radius > 0):
            raise InvalidGeometryError("Disc", "radius", self.radius, "> 0 and finite")
        _cache_floats(self, _cx=self.center[0], _cy=self.center[1], _r=self.radius)

    def signed_distance(self, p: np.ndarray) -> float:
        """‖p − center‖ − radius (m)."""
        return self.signed_distance_xy(float(p[0]), float(p[1]))

    def signed_distance_xy(self, x: float, y: float) -> float:
        """:meth:`signed_distance` of the point (x, y) given as Python floats (the per-tick path)."""
        return math.hypot(x - self._cx, y - self._cy) - self._r


@dataclass(frozen=True, eq=False)
class OrientedBox:
    """Rectangle of ``half_extents`` (hx, hy) (m) around ``center``, turned by ``yaw`` (rad, CCW about +z)."""

    center: np.ndarray
    half_extents: np.ndarray
    yaw: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", as_point("OrientedBox", "center", self.center, dim=2))
        half = as_point("OrientedBox", "half_extents", self.half_extents, dim=2)
        if not np.all(half > 0):
            raise InvalidGeometryError("OrientedBox", "half_extents", self.half_extents, "> 0 in both axes")
        object.__setattr__(self, "half_extents", half)
        if not math.isfinite(self.yaw):
            raise InvalidGeometryError("OrientedBox", "yaw", self.yaw, "finite")
        _cache_floats(
            self, _cx=self.center[0], _cy=self.center[1], _hx=half[0], _hy=half[1],
            _cos=math.cos(self.yaw), _sin=math.sin(self.yaw),
        )  # fmt: skip

    def signed_distance(self, p: np.ndarray) -> float:
        """Exact box SDF, with q = R(−yaw)(p − center) in the box frame.

        d = ‖max(|q| − h, 0)‖ + min(max_i(|q_i| − h_i), 0)
        """
        return self.signed_distance_xy(float(p[0]), float(p[1]))

    def signed_distance_xy(self, x: float, y: float) -> float:
        """:meth:`signed_distance` of the point (x, y) given as Python floats (the per-tick path)."""
        dx, dy = x - self._cx, y - self._cy
        qx = abs(self._cos * dx + self._sin * dy) - self._hx
        qy = abs(-self._sin * dx + self._cos * dy) - self._hy
        return math.hypot(max(qx, 0.0), max(qy, 0.0)) + min(max(qx, qy), 0.0)


Shape = Disc | OrientedBox | Capsule


def _cache_floats(shape: object, **values: float) -> None:
    # The clearance runs every control tick on 2-vectors, where Python float arithmetic is several
    # times cheaper than numpy's per-element indexing; the arrays stay the public fields.
    for name, value in values.items():
        object.__setattr__(shape, name, float(value))


@dataclass(frozen=True, eq=False)
class ProtectedRegion:
    """Ω_op as a non-empty union of 2-D shapes in the world floor plane.

    An empty region would make d = +∞ everywhere and silently disable L1, so it is rejected.
    """

    shapes: tuple[Shape, ...]

    def __post_init__(self) -> None:
        shapes = tuple(self.shapes)
        if not shapes:
            raise InvalidGeometryError("ProtectedRegion", "shapes", shapes, "non-empty")
        for i, shape in enumerate(shapes):
            if not isinstance(shape, (Disc, OrientedBox, Capsule)):
                raise InvalidGeometryError(
                    "ProtectedRegion", f"shapes[{i}]", shape, "a Disc, OrientedBox or Capsule"
                )
            if isinstance(shape, Capsule) and shape.dim != 2:
                raise InvalidGeometryError(
                    "ProtectedRegion", f"shapes[{i}]", f"{shape.dim}-D Capsule", "a 2-D Capsule"
                )
        object.__setattr__(self, "shapes", shapes)
        object.__setattr__(self, "_distances", tuple(shape.signed_distance_xy for shape in shapes))

    def clearance(self, reference_xy: Sequence[float] | np.ndarray) -> float:
        """Signed clearance d (m) of the navigation reference (x, y) to ∂Ω_op; d > 0 outside."""
        try:
            p = np.asarray(reference_xy, dtype=float)
        except (TypeError, ValueError) as exc:
            raise InvalidSignalError("reference_xy", f"expected 2 floats (m), got {reference_xy!r}") from exc
        if p.shape != (2,):
            raise InvalidSignalError("reference_xy", f"expected shape (2,), got {p.shape}")
        x, y = p.tolist()
        if not (math.isfinite(x) and math.isfinite(y)):
            # Lost localisation: report NaN (Python's min would drop it), and the regulator stops on NaN.
            return math.nan
        d = math.inf
        for distance in self._distances:
            d = min(d, distance(x, y))
        return d
