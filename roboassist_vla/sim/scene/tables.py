"""The three tables of the paper's lab and their floor layout.

World frame: z up, the floor at z = 0. A table is a rigid, static body whose origin sits on the
floor under the centre of its top; its long side (``length``) runs along the body's +x axis, turned
by ``yaw`` about +z. Sizes and positions in metres, angles in radians.

The defaults follow the paper's setup (operating table for the surgery, a handover table for
object transfer, a sterile/instrument table for storage) at realistic sizes, laid out 2.7-3.3 m
apart so that the robot has to walk from one to the next.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco
import numpy as np

from roboassist_vla.safety.clearance import OrientedBox
from roboassist_vla.sim.exceptions import ConfigError

OPERATING_TABLE = "operating_table"
HANDOVER_TABLE = "handover_table"
STERILE_TABLE = "sterile_table"
TABLE_NAMES: tuple[str, ...] = (OPERATING_TABLE, HANDOVER_TABLE, STERILE_TABLE)

TOP_THICKNESS = 0.04  # m
_LEG_RADIUS = 0.025  # m


@dataclass
class TableConfig:
    """One table.

    Attributes:
        length: top size along the table's x axis, m.
        width: top size along the table's y axis, m.
        height: floor to top surface, m.
        center: (x, y) of the top's centre on the floor plane, m.
        yaw: rotation of the long axis from world +x, rad.
        rgba: top colour.
    """

    length: float
    width: float
    height: float
    center: tuple[float, float]
    yaw: float = 0.0
    rgba: tuple[float, float, float, float] = (0.78, 0.8, 0.82, 1.0)

    def validate(self, name: str) -> None:
        for attr, lo, hi in (("length", 0.2, 4.0), ("width", 0.2, 2.0), ("height", 0.3, 1.5)):
            value = getattr(self, attr)
            if not lo <= value <= hi:
                raise ConfigError(f"tables.{name}.{attr}", value, f"a size in [{lo}, {hi}] m")

    @property
    def half_extents(self) -> np.ndarray:
        """(half length, half width) of the top, m."""
        return np.array([self.length / 2.0, self.width / 2.0])

    def footprint(self, margin: float = 0.0) -> OrientedBox:
        """The top's outline on the floor plane (world frame), grown by ``margin`` m on every side."""
        return OrientedBox(np.asarray(self.center, float), self.half_extents + margin, self.yaw)

    def rotation(self) -> np.ndarray:
        """2x2 rotation from the table frame to the world floor plane."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return np.array([[c, -s], [s, c]])

    def to_world(self, local_xy: np.ndarray | tuple[float, float]) -> np.ndarray:
        """A point given in the table's top frame (origin at the centre, m) on the world floor plane."""
        return np.asarray(self.center, float) + self.rotation() @ np.asarray(local_xy, float)

    def corners(self) -> np.ndarray:
        """(4, 2) world xy of the top's corners, counter-clockwise."""
        hx, hy = self.half_extents
        local = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]])
        return np.asarray(self.center, float) + local @ self.rotation().T


def _footprints_overlap(a: TableConfig, b: TableConfig, clearance: float) -> bool:
    """Separating-axis test of the two tops (oriented rectangles) grown by ``clearance`` / 2 each."""
    grow = clearance / 2.0
    for table in (a, b):
        for axis in table.rotation().T:  # the table's own x and y axes, in world coordinates
            proj_a = a.corners() @ axis
            proj_b = b.corners() @ axis
            if proj_a.max() + grow < proj_b.min() - grow or proj_b.max() + grow < proj_a.min() - grow:
                return False
    return True


@dataclass
class TableLayout:
    """Where the three tables stand. ``min_clearance`` is the smallest free gap kept between two tops
    (m): the robot must fit between them."""

    operating_table: TableConfig = field(
        default_factory=lambda: TableConfig(2.0, 0.6, 0.9, (0.6, 2.9), rgba=(0.55, 0.68, 0.72, 1.0))
    )
    handover_table: TableConfig = field(
        default_factory=lambda: TableConfig(0.8, 0.6, 0.8, (0.6, 0.0), rgba=(0.8, 0.8, 0.78, 1.0))
    )
    sterile_table: TableConfig = field(
        default_factory=lambda: TableConfig(1.2, 0.6, 0.8, (-2.6, 0.0), rgba=(0.72, 0.76, 0.8, 1.0))
    )
    min_clearance: float = 0.8

    def __post_init__(self) -> None:
        self.validate()

    def tables(self) -> dict[str, TableConfig]:
        return {name: getattr(self, name) for name in TABLE_NAMES}

    def validate(self) -> None:
        """Raise :class:`ConfigError` naming the first bad table field (size, or an overlap)."""
        tables = self.tables()
        for name, table in tables.items():
            table.validate(name)
        names = list(tables)
        for i, first in enumerate(names):
            for second in names[i + 1 :]:
                if _footprints_overlap(tables[first], tables[second], self.min_clearance):
                    raise ConfigError(
                        f"tables.{second}.center",
                        tables[second].center,
                        f"a top at least {self.min_clearance} m clear of {first}",
                    )


@dataclass(frozen=True)
class TableInfo:
    """A table in a compiled scene: its config and the names to look it up by."""

    name: str
    config: TableConfig
    body: str
    top_geom: str

    @property
    def top_z(self) -> float:
        """Height of the top surface above the floor, m."""
        return self.config.height


def add_table(spec: mujoco.MjSpec, name: str, cfg: TableConfig) -> TableInfo:
    """Add ``cfg`` as a static body: a colliding top box and four legs that only render.

    The legs do not collide: nothing in the scene touches them that the top would not stop first,
    and a static box against the floor would only add contact work.
    """
    body = spec.worldbody.add_body(name=name, pos=[*cfg.center, 0.0])
    half = cfg.yaw / 2.0
    body.quat = [math.cos(half), 0.0, 0.0, math.sin(half)]
    hx, hy = cfg.half_extents
    top_geom = f"{name}_top"
    body.add_geom(
        name=top_geom,
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[hx, hy, TOP_THICKNESS / 2.0],
        pos=[0.0, 0.0, cfg.height - TOP_THICKNESS / 2.0],
        rgba=list(cfg.rgba),
        friction=[0.8, 0.01, 0.001],
    )
    leg_half = (cfg.height - TOP_THICKNESS) / 2.0
    for i, (sx, sy) in enumerate(((1, 1), (-1, 1), (-1, -1), (1, -1))):
        body.add_geom(
            name=f"{name}_leg{i}",
            type=mujoco.mjtGeom.mjGEOM_CYLINDER,
            size=[_LEG_RADIUS, leg_half, 0.0],
            pos=[sx * (hx - 0.06), sy * (hy - 0.06), leg_half],
            rgba=[0.45, 0.47, 0.5, 1.0],
            contype=0,
            conaffinity=0,
        )
    return TableInfo(name=name, config=cfg, body=name, top_geom=top_geom)
