"""The seven object classes of the paper as graspable rigid bodies built from primitives.

Each class is a small recipe of geoms in the object's body frame: z up when the object rests in
its natural pose, ``rest_height`` the distance from the origin down to the supporting surface.
Sizes in metres, masses in kg (the total is spread over the geoms by volume), friction
coefficients are MuJoCo's (sliding, torsional, rolling). Names match the workflow YAML's object vocabulary
(``roboassist_vla/planner/workflows/procedures.yaml``).

Colours: each class has a palette of plausible real-world variants; domain randomization picks one
per episode for the geoms whose ``role`` is ``"body"`` (accents such as the cup's blue cap keep
their colour, since that is what identifies the class).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from roboassist_vla.sim.exceptions import ConfigError

_G = mujoco.mjtGeom


@dataclass(frozen=True)
class Part:
    """One primitive of an object: MuJoCo geom ``type``, ``size`` as MuJoCo reads it for that type,
    ``pos`` and (w, x, y, z) ``quat`` in the object frame, ``role`` ``"body"`` (recoloured by
    randomization) or ``"accent"`` (fixed ``rgba``)."""

    type: mujoco.mjtGeom
    size: tuple[float, ...]
    pos: tuple[float, float, float] = (0.0, 0.0, 0.0)
    quat: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)
    role: str = "body"
    rgba: tuple[float, float, float, float] = (0.5, 0.5, 0.5, 1.0)


@dataclass(frozen=True)
class ObjectClass:
    """A graspable object class.

    Attributes:
        name: class name (the registry key, used in task ids such as ``grasp_syringe``).
        parts: the primitives.
        mass: total mass, kg.
        friction: (sliding, torsional, rolling) coefficients.
        rest_height: origin height above the surface it rests on, m.
        footprint_radius: radius of a disc on the floor plane that contains the object's footprint
            (used to spawn objects without overlap), m.
        palette: body colours to choose from (RGBA).
        hands: how many hands grasp it: 2 for a class no single hand spans or lifts (its grasp task
            drives both arms and counts both hands' contacts).
        squared_yaw: when it is a task's target, it lies squared with the table edges, its yaw within
            this many rad of the table's (``None``: any yaw, uniform in [-pi, pi)).
        stiff_contact: its contacts use :data:`STIFF_CONTACT_SOLREF` / ``_SOLIMP`` instead of MuJoCo's
            defaults (for a class held only by fingertip friction, see there).
    """

    name: str
    parts: tuple[Part, ...]
    mass: float
    friction: tuple[float, float, float]
    rest_height: float
    footprint_radius: float
    palette: tuple[tuple[float, float, float, float], ...]
    hands: int = 1
    squared_yaw: float | None = None
    stiff_contact: bool = False

    def __post_init__(self) -> None:
        if self.hands not in (1, 2):
            raise ConfigError(f"objects.{self.name}.hands", self.hands, "1 or 2")
        if self.squared_yaw is not None and not 0.0 <= self.squared_yaw <= math.pi:
            raise ConfigError(f"objects.{self.name}.squared_yaw", self.squared_yaw, "in [0, pi] rad, or None")


# A quaternion that turns a cylinder/capsule's axis (+z) onto +x: a rotation of 90 degrees about +y.
_ALONG_X = (float(np.cos(np.pi / 4)), 0.0, float(np.sin(np.pi / 4)), 0.0)
_STEEL = (0.72, 0.74, 0.77, 1.0)


def _bottle() -> ObjectClass:
    # A 250 ml antiseptic bottle: 66 mm diameter, 170 mm body, a neck and a screw cap.
    return ObjectClass(
        name="bottle",
        parts=(
            Part(_G.mjGEOM_CYLINDER, (0.033, 0.075)),
            Part(_G.mjGEOM_CYLINDER, (0.014, 0.012), pos=(0.0, 0.0, 0.087)),
            Part(
                _G.mjGEOM_CYLINDER,
                (0.016, 0.01),
                pos=(0.0, 0.0, 0.105),
                role="accent",
                rgba=(0.92, 0.92, 0.92, 1.0),
            ),
        ),
        mass=0.32,
        friction=(0.9, 0.01, 0.001),
        rest_height=0.075,
        footprint_radius=0.04,
        palette=(
            (0.55, 0.35, 0.15, 1.0),
            (0.85, 0.55, 0.2, 1.0),
            (0.9, 0.9, 0.88, 1.0),
            (0.3, 0.55, 0.35, 1.0),
        ),
    )


def _blue_capped_cup() -> ObjectClass:
    # A specimen/medicine cup: 70 mm diameter, 80 mm tall, with the blue screw cap the paper names.
    return ObjectClass(
        name="blue_capped_cup",
        parts=(
            Part(_G.mjGEOM_CYLINDER, (0.035, 0.04)),
            Part(
                _G.mjGEOM_CYLINDER,
                (0.037, 0.008),
                pos=(0.0, 0.0, 0.048),
                role="accent",
                rgba=(0.1, 0.3, 0.85, 1.0),
            ),
        ),
        mass=0.09,
        friction=(0.9, 0.01, 0.001),
        rest_height=0.04,
        footprint_radius=0.042,
        palette=((0.95, 0.95, 0.95, 1.0), (0.88, 0.9, 0.86, 1.0), (0.97, 0.93, 0.85, 1.0)),
    )


def _surgical_instrument() -> ObjectClass:
    # Haemostatic forceps lying flat, closed on the first ratchet tooth as instruments are passed: two
    # 8 x 8 mm steel shanks side by side, 160 mm long, the box lock near the jaws, and the two finger
    # rings (24 mm) at the handle end. (The first model held the shanks 24 mm apart, which no pinch of
    # the Inspire hand spans at table height; a closed instrument is 16 mm across, like the syringe.)
    return ObjectClass(
        name="surgical_instrument",
        parts=(
            Part(_G.mjGEOM_BOX, (0.08, 0.004, 0.004), pos=(0.0, 0.004, 0.0)),
            Part(_G.mjGEOM_BOX, (0.08, 0.004, 0.004), pos=(0.0, -0.004, 0.0)),
            Part(_G.mjGEOM_BOX, (0.008, 0.009, 0.004), pos=(0.05, 0.0, 0.0)),
            Part(
                _G.mjGEOM_CYLINDER,
                (0.012, 0.004),
                pos=(-0.09, 0.014, 0.0),
                role="accent",
                rgba=(0.1, 0.55, 0.3, 1.0),
            ),
            Part(
                _G.mjGEOM_CYLINDER,
                (0.012, 0.004),
                pos=(-0.09, -0.014, 0.0),
                role="accent",
                rgba=(0.1, 0.55, 0.3, 1.0),
            ),
        ),
        mass=0.07,
        friction=(0.6, 0.01, 0.001),
        rest_height=0.004,
        footprint_radius=0.1,
        palette=(_STEEL, (0.8, 0.8, 0.82, 1.0), (0.62, 0.64, 0.68, 1.0)),
        stiff_contact=True,
    )


def _syringe() -> ObjectClass:
    # A 10 ml syringe lying on its side: 16 mm barrel, 95 mm long; the finger flange (a flat box)
    # keeps it from rolling, the plunger rod and thumb rest stick out behind, a capped needle in front.
    return ObjectClass(
        name="syringe",
        parts=(
            Part(_G.mjGEOM_CYLINDER, (0.008, 0.0475), quat=_ALONG_X),
            Part(_G.mjGEOM_BOX, (0.003, 0.02, 0.008), pos=(-0.047, 0.0, 0.0)),
            Part(
                _G.mjGEOM_CYLINDER,
                (0.004, 0.025),
                pos=(-0.07, 0.0, 0.0),
                quat=_ALONG_X,
                role="accent",
                rgba=(0.2, 0.45, 0.8, 1.0),
            ),
            Part(
                _G.mjGEOM_BOX,
                (0.002, 0.008, 0.008),
                pos=(-0.097, 0.0, 0.0),
                role="accent",
                rgba=(0.2, 0.45, 0.8, 1.0),
            ),
            Part(
                _G.mjGEOM_CYLINDER,
                (0.003, 0.015),
                pos=(0.062, 0.0, 0.0),
                quat=_ALONG_X,
                role="accent",
                rgba=(0.95, 0.6, 0.1, 1.0),
            ),
        ),
        mass=0.025,
        friction=(0.8, 0.01, 0.001),
        rest_height=0.008,
        footprint_radius=0.1,
        palette=((0.92, 0.94, 0.96, 1.0), (0.85, 0.9, 0.95, 1.0)),
    )


def _gauze() -> ObjectClass:
    # A stack of folded 10 x 10 cm gauze swabs, 15 mm thick.
    return ObjectClass(
        name="gauze",
        parts=(Part(_G.mjGEOM_BOX, (0.05, 0.05, 0.0075)),),
        mass=0.03,
        friction=(1.1, 0.02, 0.002),
        rest_height=0.0075,
        footprint_radius=0.072,
        palette=((0.97, 0.97, 0.95, 1.0), (0.94, 0.95, 0.97, 1.0), (0.98, 0.96, 0.92, 1.0)),
    )


def _surgical_drape() -> ObjectClass:
    # A folded disposable drape: 25 x 18 cm, 35 mm thick, sterile blue or green. No single hand lifts it
    # off the table (EdgeGraspExpert's drag to the edge: 0/50; its far side is beyond the finger hook's
    # reach, the drag needs 38 N down against the palm's ~15 N, and it is thicker than the 3.2 cm pinch
    # gap): it is taken with two hands, a palm squeezing each 18 cm end face (BimanualGraspExpert). Folded
    # drapes are laid out squared in stacks on the sterile table (``squared_yaw``: within 0.1 rad, as the
    # box), and the squeeze needs the end faces to the robot's left and right: held >= 12 cm through the
    # full lift and a 3 s hold, within 0.1 rad 50/50 seeds; 0.2 rad 11/12; 0.35 rad 6/12 (seeds 0-11; of
    # the drapes turned more than 0.15 rad, 2 of 9 were held).
    return ObjectClass(
        name="surgical_drape",
        parts=(Part(_G.mjGEOM_BOX, (0.125, 0.09, 0.0175)),),
        mass=0.35,
        friction=(1.1, 0.02, 0.002),
        rest_height=0.0175,
        footprint_radius=0.155,
        palette=((0.25, 0.45, 0.75, 1.0), (0.2, 0.55, 0.6, 1.0), (0.3, 0.6, 0.4, 1.0)),
        hands=2,
        squared_yaw=0.1,
    )


def _aluminum_box() -> ObjectClass:
    # A sterilisation container (transport box): 30 x 18 x 9 cm, ~1 kg, lid rim and end handles (8 cm
    # wide, 1.2 cm thick, 2.4 cm proud of the end faces). No Inspire hand spans it (a 9 cm palm against
    # 18-35 cm), and lifted by one end the far end stays on the table: it is carried with two hands, one
    # on each end, as people carry it. Scrub staff set these containers down squared with the edges of
    # the back table (``squared_yaw``: within 0.1 rad, ~6 deg), and the two-hand grasp needs the handles
    # to the robot's left and right: turned, the far handle lies further ahead (2.3 cm at 0.13 rad) at
    # the edge of the arms' reach. BimanualGraspExpert, box held >= 12 cm after the lift: within 0.1 rad
    # 50/50 seeds; 0.2 rad 11/12; 0.35 rad 4/12 (seeds 0-11).
    return ObjectClass(
        name="aluminum_box",
        parts=(
            Part(_G.mjGEOM_BOX, (0.15, 0.09, 0.04)),
            Part(_G.mjGEOM_BOX, (0.153, 0.093, 0.006), pos=(0.0, 0.0, 0.046)),
            Part(_G.mjGEOM_BOX, (0.012, 0.04, 0.006), pos=(0.162, 0.0, 0.03), role="accent", rgba=_STEEL),
            Part(_G.mjGEOM_BOX, (0.012, 0.04, 0.006), pos=(-0.162, 0.0, 0.03), role="accent", rgba=_STEEL),
        ),
        mass=1.1,
        friction=(0.6, 0.01, 0.001),
        rest_height=0.04,
        footprint_radius=0.19,
        palette=((0.78, 0.79, 0.8, 1.0), (0.7, 0.72, 0.75, 1.0), (0.82, 0.8, 0.76, 1.0)),
        hands=2,
        squared_yaw=0.1,
    )


OBJECT_CLASSES: dict[str, ObjectClass] = {
    c.name: c
    for c in (_bottle(), _blue_capped_cup(), _surgical_instrument(), _syringe(), _gauze(), _surgical_drape(),
              _aluminum_box())
}  # fmt: skip
"""The registry of object classes, by class name (in the paper's order)."""

OBJECT_CLASS_NAMES: tuple[str, ...] = tuple(OBJECT_CLASSES)


def object_class(name: str, field: str = "objects") -> ObjectClass:
    """The class called ``name``; an unknown name is a :class:`ConfigError` naming ``field``."""
    if name not in OBJECT_CLASSES:
        raise ConfigError(field, name, f"one of {list(OBJECT_CLASSES)}")
    return OBJECT_CLASSES[name]


@dataclass(frozen=True)
class ObjectInfo:
    """An object in a compiled scene: its class and the names of its body, free joint and geoms."""

    cls: ObjectClass
    body: str
    joint: str
    geoms: tuple[str, ...]
    body_geoms: tuple[str, ...]  # the geoms randomization recolours


# Solver parameters of a ``stiff_contact`` class's geoms: MuJoCo's soft contacts let an object held by
# friction alone creep (the regularised friction force needs a slip velocity to build up, the more the
# softer the contact). The instrument's lateral pinch touches the 8 mm bar with two fingertips at its
# top edges and crept 3 mm out of the walking robot's hand in 1.4 s. A stiffer, less regularised
# contact (solref time constant 5 ms, twice and a half the 2 ms step; impedance 0.99-0.999) creeps ~24x
# less (tests/sim/test_contact_creep.py: 0.8 mm -> 0.03 mm in 2 s), at no cost per step, unlike
# MuJoCo's noslip pass. ``solmix`` makes these win the average with any geom they touch
# (fingertips, tables) without changing friction, which stays the larger of the two.
STIFF_CONTACT_SOLREF = (0.005, 1.0)
STIFF_CONTACT_SOLIMP = (0.99, 0.999, 0.001, 0.5, 2.0)
STIFF_CONTACT_SOLMIX = 1000.0


def set_stiff_contact(geom: mujoco.MjsGeom) -> None:
    """Give ``geom`` (a spec geom) the stiff contact of a ``stiff_contact`` class (constants above)."""
    geom.solref = list(STIFF_CONTACT_SOLREF)
    geom.solimp = list(STIFF_CONTACT_SOLIMP)
    geom.solmix = STIFF_CONTACT_SOLMIX


# Objects collide with everything (bit 0: the world and the robot's body; bit 1: the hands; bit 2:
# other objects; bit 3: the surgeon). The hands carry bit 1 only, so fingers of one hand never
# collide with each other (their capsules nearly touch by design) but do touch objects and tables.
OBJECT_CONTYPE = 1 << 2
OBJECT_CONAFFINITY = 0b1111
HAND_CONTYPE = 1 << 1
HAND_CONAFFINITY = 0b1101
SURGEON_CONTYPE = 1 << 3
SURGEON_CONAFFINITY = 0b0111


def _part_volume(part: Part) -> float:
    s = part.size
    if part.type == _G.mjGEOM_BOX:
        return 8.0 * s[0] * s[1] * s[2]
    if part.type == _G.mjGEOM_CYLINDER:
        return 2.0 * np.pi * s[0] ** 2 * s[1]
    if part.type == _G.mjGEOM_SPHERE:
        return 4.0 / 3.0 * np.pi * s[0] ** 3
    raise ConfigError("objects.part.type", part.type, "box, cylinder or sphere")


def _part_frame(part: Part) -> tuple[np.ndarray, np.ndarray]:
    """A part's bounding-box half sizes (cylinders and spheres as their boxes) and its rotation
    matrix in the object frame."""
    s = part.size
    half = (
        s
        if part.type == _G.mjGEOM_BOX
        else ((s[0],) * 3 if part.type == _G.mjGEOM_SPHERE else (s[0], s[0], s[1]))
    )
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, np.asarray(part.quat, dtype=float))
    return np.asarray(half[:3], dtype=float), rot.reshape(3, 3)


def bounding_half_extents(cls: ObjectClass) -> np.ndarray:
    """Half extents (m) along the object frame's axes of the box centred on its origin that holds every
    part (cylinders and spheres counted as their bounding boxes)."""
    corners = []
    for part in cls.parts:
        half, rot = _part_frame(part)
        corners.append(np.abs(np.asarray(part.pos[:3])) + np.abs(rot) @ half)
    return np.max(corners, axis=0)


def footprint_half_extents(cls: ObjectClass) -> tuple[float, float]:
    """Half extents (m) along the object frame's x and y of the box that holds every part's floor
    projection (:func:`bounding_half_extents`)."""
    hx, hy, _ = bounding_half_extents(cls)
    return float(hx), float(hy)


def depth_below_origin(cls: ObjectClass, rotation: np.ndarray) -> float:
    """How far (m) the object's lowest point is below its origin when its frame has the 3x3
    ``rotation`` relative to a z-up frame (parts counted as their bounding boxes). Resting in its
    natural pose (identity) this is ``rest_height``; a gauze held on its edge hangs ~5 cm below."""
    rotation = np.asarray(rotation, dtype=float)
    lowest = []
    for part in cls.parts:
        half, rot = _part_frame(part)
        world = rotation @ rot
        lowest.append(float((rotation @ np.asarray(part.pos, dtype=float))[2] - np.abs(world[2]) @ half))
    return -min(lowest)


def add_object(
    spec: mujoco.MjSpec, cls: ObjectClass, name: str, pos: tuple[float, float, float]
) -> ObjectInfo:
    """Add one instance of ``cls`` as a free body called ``name`` at world ``pos`` (m)."""
    body = spec.worldbody.add_body(name=name, pos=list(pos))
    joint = f"{name}_free"
    body.add_freejoint(name=joint)
    volumes = np.array([_part_volume(p) for p in cls.parts])
    masses = cls.mass * volumes / volumes.sum()
    geoms: list[str] = []
    body_geoms: list[str] = []
    for i, (part, mass) in enumerate(zip(cls.parts, masses, strict=True)):
        geom = f"{name}_geom{i}"
        added = body.add_geom(
            name=geom, type=part.type, size=list(part.size) + [0.0] * (3 - len(part.size)),
            pos=list(part.pos), quat=list(part.quat), mass=float(mass), friction=list(cls.friction),
            rgba=list(cls.palette[0] if part.role == "body" else part.rgba),
            contype=OBJECT_CONTYPE, conaffinity=OBJECT_CONAFFINITY, condim=4,
        )  # fmt: skip
        if cls.stiff_contact:
            set_stiff_contact(added)
        geoms.append(geom)
        if part.role == "body":
            body_geoms.append(geom)
    return ObjectInfo(cls=cls, body=name, joint=joint, geoms=tuple(geoms), body_geoms=tuple(body_geoms))
