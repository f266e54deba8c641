"""An Inspire-style dexterous hand (RH56 family, as on the paper's G1), built from primitives.

No Inspire MJCF ships in any package, so the hand is built here with the real one's layout and
sizes (palm ~90 x 72 x 32 mm, ~0.5 kg, four two-phalanx fingers and a three-segment thumb) and its
actuation: **6 actuators** - thumb yaw, thumb flexion, index, middle, ring, little - where each
finger's distal joint follows its proximal joint through a joint-equality coupling, as the real
hand's linkages do. Actuators are position servos (PD inside MuJoCo), commands in radians.

Frames (the wrist frame of :mod:`roboassist_vla.sim.hands.base`): fingers extend along +x, the
palm faces ``n = palm_normal_sign(side)`` along y, the thumb sits on the +z edge. A positive
finger angle is flexion toward the palm.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from roboassist_vla.sim.hands.base import HandModel, Side, palm_normal_sign

FINGERS: tuple[str, ...] = ("index", "middle", "ring", "little")


@dataclass(frozen=True)
class InspireGeometry:
    """Dimensions in metres, masses in kg, angles in radians."""

    mount_offset: float = 0.045  # wrist_yaw_link origin -> palm base, along +x
    palm_half: tuple[float, float, float] = (0.045, 0.016, 0.036)  # (length, thickness, width) / 2
    palm_mass: float = 0.36
    finger_radius: float = 0.008
    finger_z: tuple[float, ...] = (0.027, 0.009, -0.009, -0.027)  # index..little across the palm
    proximal_length: tuple[float, ...] = (0.036, 0.040, 0.036, 0.030)
    distal_length: tuple[float, ...] = (0.030, 0.032, 0.030, 0.026)
    phalanx_mass: float = 0.015
    finger_range: tuple[float, float] = (0.0, 1.47)
    distal_coupling: float = 1.1  # distal angle = ratio x proximal angle (linkage-driven)
    thumb_radius: float = 0.009
    # Thumb base (palm frame; y toward the palm side) and, at zero yaw, its angle from the fingers' axis
    # (+x) toward +z. Chosen so that fully opposed and flexed, the thumb tip stands under the middle of the
    # palm's width 4.1 cm below its surface and 1 cm behind the finger roots, a post the curling index and
    # middle tips close onto (a claw pinch of thin objects from a table; measured in the palm-site frame
    # with tests/control/test_hand_control.py); the first layout (45 deg, z 0.029 m) left the pinched
    # thumb tip 4.4 cm from the index tip, nearer the wrist. At zero yaw the thumb still lies in the palm
    # plane, where the power grasp needs it.
    thumb_base: tuple[float, float, float] = (0.02, 0.012, 0.035)
    thumb_angle: float = math.pi / 6
    thumb_lengths: tuple[float, float, float] = (0.035, 0.032, 0.028)  # metacarpal, proximal, distal
    thumb_yaw_range: tuple[float, float] = (0.0, 1.3)
    thumb_flex_range: tuple[float, float] = (0.0, 0.6)
    thumb_distal_coupling: float = 1.2
    servo_kp: float = 2.0  # N m / rad; with forcerange ~ the real hand's ~10 N fingertip force
    servo_force: float = 1.0  # N m
    armature: float = 0.002  # reflected rotor inertia, kg m^2; also keeps 2 ms steps stable
    friction: tuple[float, float, float] = (1.2, 0.02, 0.001)


# Set explicitly: the hand hangs under the G1's ``g1_29dof`` default class, whose geoms collide with
# nothing (contype = conaffinity = 0); a hand must touch what it grasps. Scenes may refine the bits.
_COLLIDES = {"contype": 1, "conaffinity": 1}
_PALM_RGBA = (0.74, 0.75, 0.78, 1.0)
_FINGER_RGBA = (0.13, 0.13, 0.14, 1.0)


def _add_phalanx(
    parent: mujoco.MjsBody,
    name: str,
    pos: np.ndarray,
    axis: np.ndarray,
    direction: np.ndarray,
    length: float,
    radius: float,
    joint_range: tuple[float, float],
    geo: InspireGeometry,
) -> tuple[mujoco.MjsBody, str, str]:
    """A body with one hinge and one capsule along ``direction``; returns (body, joint, geom)."""
    body = parent.add_body(name=name, pos=pos.tolist())
    joint_name = f"{name}_joint"
    body.add_joint(
        name=joint_name,
        type=mujoco.mjtJoint.mjJNT_HINGE,
        axis=axis.tolist(),
        range=list(joint_range),
        armature=geo.armature,
        damping=0.02,
    )
    geom_name = f"{name}_geom"
    body.add_geom(
        name=geom_name,
        type=mujoco.mjtGeom.mjGEOM_CAPSULE,
        fromto=[0, 0, 0, *(direction * length).tolist()],
        size=[radius, 0, 0],
        mass=geo.phalanx_mass,
        rgba=_FINGER_RGBA,
        friction=list(geo.friction),
        **_COLLIDES,
        condim=4,
    )
    return body, joint_name, geom_name


def _couple(spec: mujoco.MjSpec, follower: str, leader: str, ratio: float) -> None:
    """follower = ratio * leader, as a joint equality (the real hand's linkage)."""
    eq = spec.add_equality(type=mujoco.mjtEq.mjEQ_JOINT, name1=follower, name2=leader)
    eq.data[:5] = [0.0, ratio, 0.0, 0.0, 0.0]


def _add_servo(spec: mujoco.MjSpec, name: str, joint: str, geo: InspireGeometry) -> str:
    act = spec.add_actuator(name=name, target=joint, trntype=mujoco.mjtTrn.mjTRN_JOINT)
    act.set_to_position(kp=geo.servo_kp, dampratio=1.0, inheritrange=True)
    act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
    act.forcerange = [-geo.servo_force, geo.servo_force]
    return name


def add_inspire_hand(
    spec: mujoco.MjSpec, wrist: mujoco.MjsBody, side: Side, geometry: InspireGeometry | None = None
) -> HandModel:
    """Build the hand under ``wrist`` and return the names of its parts (prefix ``<side>_hand_``)."""
    geo = geometry or InspireGeometry()
    n = palm_normal_sign(side)
    p = f"{side}_hand_"
    flex_axis = np.array([0.0, 0.0, n])  # rotates +x toward the palm side (n along y)
    along_x = np.array([1.0, 0.0, 0.0])

    palm = wrist.add_body(name=f"{p}palm", pos=[geo.mount_offset, 0, 0])
    lx, ly, lz = geo.palm_half
    palm.add_geom(
        name=f"{p}palm_geom",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        pos=[lx, 0, 0],
        size=[lx, ly, lz],
        mass=geo.palm_mass,
        rgba=_PALM_RGBA,
        friction=list(geo.friction),
        **_COLLIDES,
    )
    palm_site = f"{p}grasp_site"
    palm.add_site(name=palm_site, pos=[lx * 1.3, n * (ly + 0.02), 0], size=[0.006, 0, 0])

    actuators: list[str] = []
    joints: list[str] = []
    geoms: list[str] = [f"{p}palm_geom"]
    tips: list[str] = []

    # Thumb: yaw about the palm's long axis swings it from the palm plane over the palm; flexion
    # curls it palmward; the distal segment follows the flexion.
    thumb_dir = np.array([np.cos(geo.thumb_angle), 0.0, np.sin(geo.thumb_angle)])
    thumb_flex_axis = np.cross(thumb_dir, [0.0, n, 0.0])
    bx, by, bz = geo.thumb_base
    base = palm.add_body(name=f"{p}thumb_base", pos=[bx, n * by, bz])
    yaw_joint = f"{p}thumb_yaw_joint"
    base.add_joint(
        name=yaw_joint,
        type=mujoco.mjtJoint.mjJNT_HINGE,
        axis=[-n, 0.0, 0.0],
        range=list(geo.thumb_yaw_range),
        armature=geo.armature,
        damping=0.02,
    )
    l_meta, l_prox, l_dist = geo.thumb_lengths
    base.add_geom(
        name=f"{p}thumb_metacarpal_geom",
        type=mujoco.mjtGeom.mjGEOM_CAPSULE,
        fromto=[0, 0, 0, *(thumb_dir * l_meta).tolist()],
        size=[geo.thumb_radius, 0, 0],
        mass=2 * geo.phalanx_mass,
        rgba=_FINGER_RGBA,
        friction=list(geo.friction),
        **_COLLIDES,
    )
    prox, flex_joint, prox_geom = _add_phalanx(
        base, f"{p}thumb_proximal", thumb_dir * l_meta, thumb_flex_axis, thumb_dir, l_prox,
        geo.thumb_radius, geo.thumb_flex_range, geo,
    )  # fmt: skip
    lo, hi = geo.thumb_flex_range
    _, dist_joint, dist_geom = _add_phalanx(
        prox, f"{p}thumb_distal", thumb_dir * l_prox, thumb_flex_axis, thumb_dir, l_dist,
        geo.thumb_radius, (lo, hi * geo.thumb_distal_coupling), geo,
    )  # fmt: skip
    _couple(spec, dist_joint, flex_joint, geo.thumb_distal_coupling)
    spec.body(f"{p}thumb_distal").add_site(name=f"{p}thumb_tip", pos=(thumb_dir * l_dist).tolist())
    actuators += [_add_servo(spec, f"{p}thumb_yaw", yaw_joint, geo),
                  _add_servo(spec, f"{p}thumb_flex", flex_joint, geo)]  # fmt: skip
    joints += [yaw_joint, flex_joint, dist_joint]
    geoms += [f"{p}thumb_metacarpal_geom", prox_geom, dist_geom]
    tips.append(f"{p}thumb_tip")

    lo, hi = geo.finger_range
    for i, finger in enumerate(FINGERS):
        root = np.array([2 * lx, n * 0.004, geo.finger_z[i]])
        prox, prox_joint, prox_geom = _add_phalanx(
            palm, f"{p}{finger}_proximal", root, flex_axis, along_x, geo.proximal_length[i],
            geo.finger_radius, geo.finger_range, geo,
        )  # fmt: skip
        _, dist_joint, dist_geom = _add_phalanx(
            prox, f"{p}{finger}_distal", along_x * geo.proximal_length[i], flex_axis, along_x,
            geo.distal_length[i], geo.finger_radius, (lo, hi * geo.distal_coupling), geo,
        )  # fmt: skip
        _couple(spec, dist_joint, prox_joint, geo.distal_coupling)
        tip = f"{p}{finger}_tip"
        spec.body(f"{p}{finger}_distal").add_site(name=tip, pos=[geo.distal_length[i], 0, 0])
        actuators.append(_add_servo(spec, f"{p}{finger}", prox_joint, geo))
        joints += [prox_joint, dist_joint]
        geoms += [prox_geom, dist_geom]
        tips.append(tip)

    return HandModel(
        side=side,
        actuators=tuple(actuators),
        joints=tuple(joints),
        palm_site=palm_site,
        fingertip_sites=tuple(tips),
        geoms=tuple(geoms),
    )
