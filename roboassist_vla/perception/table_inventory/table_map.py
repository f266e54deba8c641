"""The furniture map the inventory is read against: table tops and the handover table's slots.

A table top is an oriented rectangle in the floor plane at a known height (world frame, m, rad); the
map is static for an episode (the room's layout, as a navigation map), given by the caller. A slot
is an oriented rectangle on a table (a place target of the planner's ``handover_table/slot_k``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class SlotArea:
    """Slot ``name``: centre (x, y) m, half extents (along the table, across) m, on the table's yaw."""

    name: str
    center: tuple[float, float]
    half: tuple[float, float]


@dataclass(frozen=True)
class TableTop:
    """Table ``name``: top centre (x, y) m, yaw rad, half extents (along its length, across) m, top
    height z m, and its slots (none for a plain storage table)."""

    name: str
    center: tuple[float, float]
    yaw: float
    half: tuple[float, float]
    top_z: float
    slots: tuple[SlotArea, ...] = ()

    def to_local(self, xy: np.ndarray) -> np.ndarray:
        """(N, 2) world xy -> the table frame (x along its length), m."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        d = np.asarray(xy, float) - np.asarray(self.center)
        return np.stack([c * d[..., 0] + s * d[..., 1], -s * d[..., 0] + c * d[..., 1]], axis=-1)

    def to_world(self, local: np.ndarray) -> np.ndarray:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        p = np.asarray(local, float)
        x = c * p[..., 0] - s * p[..., 1] + self.center[0]
        y = s * p[..., 0] + c * p[..., 1] + self.center[1]
        return np.stack([x, y], axis=-1)

    def contains(self, xy: np.ndarray, margin: float = 0.0) -> np.ndarray:
        """Which of the (N, 2) world points lie on the top, ``margin`` m inside its edges."""
        p = np.abs(self.to_local(xy))
        return (p[..., 0] <= self.half[0] - margin) & (p[..., 1] <= self.half[1] - margin)

    def slot_of(self, xy: np.ndarray) -> str | None:
        """The slot whose centre is nearest to ``xy`` (the rule privileged perception uses), or None."""
        if not self.slots:
            return None
        d = [math.dist(tuple(xy), s.center) for s in self.slots]
        return self.slots[int(np.argmin(d))].name


def table_at(tables: tuple[TableTop, ...], xyz: np.ndarray, tolerance_m: float = 0.05) -> TableTop | None:
    """The table whose top holds the point ``xyz`` (inside its footprint, at most ``tolerance_m``
    below its top), or None."""
    for table in tables:
        if bool(table.contains(np.asarray(xyz[:2])[None])[0]) and xyz[2] >= table.top_z - tolerance_m:
            return table
    return None
