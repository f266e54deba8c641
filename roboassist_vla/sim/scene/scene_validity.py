"""Whether a sampled scene leaves every grasp target graspable: a pure predicate with its reasons.

A scene is a set of :class:`Placement` s (an object class at a world pose on a table; a grasp
target also carries its :class:`GraspArea`). :func:`check_scene` returns every :class:`SceneProblem`:

- ``overlap``: two objects' footprints overlap;
- ``too_close``: a target's footprint is nearer than ``min_gap`` to another object's footprint;
- ``in_clear_disc``: an object's footprint enters a target's clear disc (a two-hand target's room for
  both hands);
- ``off_table``: an object's footprint reaches past the top of its table;
- ``outside_area``: a target's origin lies more than :data:`AREA_TOLERANCE_M` outside its grasp area
  (the spawn region its grasp expects).

A footprint is the convex hull of the object's floor projection (every part, round parts as
circumscribed 16-gons, so it holds the true outline); gaps are the exact distances
between those polygons, negative (the penetration depth) where they overlap. World floor plane
(x, y), metres, radians.

:data:`MIN_TARGET_GAP_M`: the room a hand needs beside a grasped object, from the Inspire hand's own
geometry (:class:`~roboassist_vla.sim.hands.inspire.InspireGeometry`): the palm's thickness
(2 x 16 mm), the widest part of the hand that comes to lie against an object's side (the one-hand
wrap presses the palm against the object from the robot's right); the digits that close round an
object (the wrap's fingers, the pinches' fingers and thumb post) are 16 mm (finger) and 18 mm (thumb)
across. It is a floor, not a guarantee: the approach path (the wrap's 9 cm slide in from the right,
the pinches' descent) is not checked.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from functools import lru_cache
from typing import Literal, get_args

import mujoco
import numpy as np

from roboassist_vla.sim.exceptions import ConfigError
from roboassist_vla.sim.hands.inspire import InspireGeometry
from roboassist_vla.sim.scene.objects import ObjectClass, Part
from roboassist_vla.sim.scene.tables import TableConfig

MIN_TARGET_GAP_M = 2.0 * InspireGeometry().palm_half[1]
_ROUND_SIDES = 16
_TOL = 1e-9  # m: float noise of a sampler that clamps exactly to a bound
# A spawn region is drawn world-aligned, but the clamp that keeps a footprint on its table pushes the
# origin along the table's axes: on a table turned by its 0.03 rad jitter, a 6 cm push (a 10 cm
# footprint disc and the 3 cm edge margin against the grasp region's near side, 7 cm from the edge)
# crosses a world-aligned side by up to 1.8 mm. No grasp notices that: its grasp point is jittered by
# 4 mm (``GraspStyle.jitter``).
AREA_TOLERANCE_M = 0.002

ProblemKind = Literal["overlap", "too_close", "in_clear_disc", "off_table", "outside_area"]
PROBLEM_KINDS: tuple[ProblemKind, ...] = get_args(ProblemKind)


@dataclass(frozen=True)
class GraspArea:
    """Where a grasp target must lie for its grasp: its origin within ``half_extents`` (world x, y; m)
    of ``center`` (world, m); ``clear_radius`` (m): no other footprint inside this disc around its
    origin (``None``: no such disc)."""

    center: tuple[float, float]
    half_extents: tuple[float, float]
    clear_radius: float | None = None


@dataclass(frozen=True)
class Placement:
    """One sampled object: ``cls`` with its origin at world ``xy`` (m), turned by ``yaw`` (rad) about
    +z, resting on ``table`` (called ``table_name``); ``target``: its grasp area if the robot grasps it
    where it lies (``None``: a distractor)."""

    cls: ObjectClass
    xy: tuple[float, float]
    yaw: float
    table_name: str
    table: TableConfig
    target: GraspArea | None = None


@dataclass(frozen=True)
class SceneProblem:
    """One reason a scene is invalid: ``kind`` (see the module docstring), the object at fault (the
    target, for a pair with one) and the other one, ``value`` (m: the gap, overhang or distance
    outside) against ``limit`` (m)."""

    kind: ProblemKind
    obj: str
    other: str | None
    value: float
    limit: float

    def __str__(self) -> str:
        mm = 1000.0
        if self.kind == "overlap":
            return f"{self.obj} overlaps {self.other} by {-self.value * mm:.1f} mm"
        if self.kind == "too_close":
            return (f"{self.obj} is {self.value * mm:.1f} mm from {self.other} (a hand beside the grasp "
                    f"needs {self.limit * mm:.0f} mm)")  # fmt: skip
        if self.kind == "in_clear_disc":
            return (f"{self.other} is {self.value * mm:.1f} mm from {self.obj}'s centre, inside its "
                    f"{self.limit * mm:.0f} mm clear disc")  # fmt: skip
        if self.kind == "off_table":
            return f"{self.obj} reaches {self.value * mm:.1f} mm past the edge of the {self.other}"
        return f"{self.obj} lies {self.value * mm:.1f} mm outside its grasp area"


@dataclass(frozen=True)
class SceneCheck:
    """The result of :func:`check_scene`: every problem found, in a fixed order."""

    problems: tuple[SceneProblem, ...]

    @property
    def valid(self) -> bool:
        return not self.problems


def check_scene(placements: Mapping[str, Placement], min_gap: float = MIN_TARGET_GAP_M) -> SceneCheck:
    """Every problem of the scene ``placements`` (by object name), with ``min_gap`` (m) between a
    target's footprint and any other footprint; an empty :class:`SceneCheck` is a valid scene."""
    if not min_gap >= 0.0:
        raise ConfigError("scene.min_gap", min_gap, "a gap >= 0 m")
    names = list(placements)
    shapes = {n: world_footprint(p) for n, p in placements.items()}
    problems: list[SceneProblem] = []
    for name in names:
        p = placements[name]
        overhang = _overhang(shapes[name], p.table)
        if overhang > _TOL:
            problems.append(SceneProblem("off_table", name, p.table_name, overhang, 0.0))
        if p.target is not None:
            outside = _outside_area(p.xy, p.target)
            if outside > AREA_TOLERANCE_M:
                problems.append(SceneProblem("outside_area", name, None, outside, AREA_TOLERANCE_M))
    for i, a in enumerate(names):
        for b in names[i + 1 :]:
            problems += _pair_problems(a, b, placements, shapes, min_gap)
    return SceneCheck(tuple(problems))


def _pair_problems(
    a: str, b: str, placements: Mapping[str, Placement], shapes: Mapping[str, np.ndarray], min_gap: float
) -> list[SceneProblem]:
    # A pair's problem names the target first (``a`` when both or neither are targets).
    first, second = (b, a) if placements[a].target is None and placements[b].target is not None else (a, b)
    gap = polygon_gap(shapes[a], shapes[b])
    if gap < -_TOL:
        return [SceneProblem("overlap", first, second, gap, 0.0)]
    out = []
    if placements[first].target is not None and gap < min_gap - _TOL:
        out.append(SceneProblem("too_close", first, second, gap, min_gap))
    for target, other in ((a, b), (b, a)):
        area = placements[target].target
        if area is not None and area.clear_radius is not None:
            dist = point_polygon_distance(np.asarray(placements[target].xy, float), shapes[other])
            if dist < area.clear_radius - _TOL:
                out.append(SceneProblem("in_clear_disc", target, other, dist, area.clear_radius))
    return out


def _overhang(shape: np.ndarray, table: TableConfig) -> float:
    """How far (m) the footprint ``shape`` reaches past the table top's edge (<= 0: on the top)."""
    local = (shape - np.asarray(table.center, float)) @ table.rotation()
    return float(np.max(np.abs(local) - table.half_extents))


def _outside_area(xy: tuple[float, float], area: GraspArea) -> float:
    """How far (m) ``xy`` lies outside ``area``'s box (<= 0: inside)."""
    d = np.abs(np.asarray(xy, float) - np.asarray(area.center, float)) - np.asarray(area.half_extents, float)
    return float(np.linalg.norm(np.maximum(d, 0.0)) if np.any(d > 0.0) else np.max(d))


# ------------------------------------------------------------------------------------ footprints
@lru_cache(maxsize=64)
def footprint_polygon(cls: ObjectClass) -> np.ndarray:
    """(N, 2) counter-clockwise vertices of ``cls``'s footprint in its own frame (m): the convex hull of
    every part's floor projection, round parts as circumscribed 16-gons."""
    hull = convex_hull(np.concatenate([_part_points(part) for part in cls.parts])[:, :2])
    hull.setflags(write=False)
    return hull


def _part_points(part: Part) -> np.ndarray:
    """(N, 3) points in the object frame (m) whose convex hull contains ``part``."""
    size = part.size
    angles = 2.0 * math.pi * np.arange(_ROUND_SIDES) / _ROUND_SIDES
    r = size[0] / math.cos(math.pi / _ROUND_SIDES)  # circumscribed: the polygon holds the circle
    ring = np.stack([r * np.cos(angles), r * np.sin(angles), np.zeros_like(angles)], axis=1)
    if part.type == mujoco.mjtGeom.mjGEOM_SPHERE:  # any turn: its floor projection is the disc
        return ring + np.asarray(part.pos, float)
    if part.type == mujoco.mjtGeom.mjGEOM_BOX:
        signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
        local = signs * np.asarray(size[:3])
    elif part.type == mujoco.mjtGeom.mjGEOM_CYLINDER:  # the hull of its two end rings
        cap = np.array([0.0, 0.0, size[1]])
        local = np.concatenate([ring - cap, ring + cap])
    else:
        raise ConfigError("objects.part.type", part.type, "box, cylinder or sphere")
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, np.asarray(part.quat, dtype=float))
    return local @ rot.reshape(3, 3).T + np.asarray(part.pos, float)


def world_footprint(p: Placement) -> np.ndarray:
    """(N, 2) counter-clockwise world vertices (m) of the placed object's footprint."""
    c, s = math.cos(p.yaw), math.sin(p.yaw)
    return footprint_polygon(p.cls) @ np.array([[c, s], [-s, c]]) + np.asarray(p.xy, float)


def convex_hull(points: np.ndarray) -> np.ndarray:
    """Counter-clockwise convex hull of (N, 2) points, collinear points dropped (monotone chain)."""
    pts = sorted(set(map(tuple, np.round(np.asarray(points, float), 12))))
    if len(pts) < 3:
        return np.asarray(pts, float)

    def half(seq: list[tuple[float, float]]) -> list[tuple[float, float]]:
        out: list[tuple[float, float]] = []
        for q in seq:
            while len(out) >= 2 and _cross(out[-2], out[-1], q) <= 0.0:
                out.pop()
            out.append(q)
        return out

    lower, upper = half(pts), half(pts[::-1])
    return np.asarray(lower[:-1] + upper[:-1], float)


def _cross(o: tuple[float, float], a: tuple[float, float], b: tuple[float, float]) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


# ------------------------------------------------------------------------------------- distances
def polygon_gap(a: np.ndarray, b: np.ndarray) -> float:
    """Signed gap (m) between convex polygons ``a`` and ``b`` ((N, 2), counter-clockwise): their exact
    distance when apart, minus the penetration depth (the least push along an edge normal that
    separates them) when they overlap, 0 when they touch."""
    depth = math.inf
    for poly in (a, b):
        edges = np.roll(poly, -1, axis=0) - poly
        normals = np.stack([edges[:, 1], -edges[:, 0]], axis=1) / np.linalg.norm(edges, axis=1)[:, None]
        pa, pb = a @ normals.T, b @ normals.T
        overlap = np.minimum(pa.max(0), pb.max(0)) - np.maximum(pa.min(0), pb.min(0))
        if np.any(overlap < 0.0):  # a separating axis: the true distance is vertex to edge
            return min(_points_to_edges(a, b), _points_to_edges(b, a))
        depth = min(depth, float(overlap.min()))
    return -depth


def point_polygon_distance(point: np.ndarray, poly: np.ndarray) -> float:
    """Distance (m) from ``point`` to the convex polygon ``poly`` (0 inside it)."""
    edges = np.roll(poly, -1, axis=0) - poly
    if np.all(edges[:, 0] * (point[1] - poly[:, 1]) - edges[:, 1] * (point[0] - poly[:, 0]) >= 0.0):
        return 0.0
    return _points_to_edges(np.asarray(point, float)[None, :], poly)


def _points_to_edges(points: np.ndarray, poly: np.ndarray) -> float:
    """Least distance (m) from any of ``points`` to any edge of ``poly``."""
    start = poly
    edge = np.roll(poly, -1, axis=0) - poly
    rel = points[:, None, :] - start[None, :, :]
    t = np.clip(np.sum(rel * edge, axis=2) / np.sum(edge * edge, axis=1), 0.0, 1.0)
    nearest = start[None, :, :] + t[..., None] * edge[None, :, :]
    return float(np.min(np.linalg.norm(points[:, None, :] - nearest, axis=2)))
