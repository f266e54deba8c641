"""How the two hands hold a two-hand class (``ObjectClass.hands == 2``), as people carry them: the
aluminium box with a hand under each end handle, the folded surgical drape squeezed between two palms
on its end faces (the class's :class:`BimanualGraspStyle` ``grip``, :data:`BIMANUAL_STYLES`); the arm
posture the IK is pulled toward for it (:data:`CARRY_POSTURE`); each palm's pose for an object pose
(:func:`bimanual_palm_poses`).

Shared by the two-hand grasp and place experts
(:class:`~roboassist_vla.data.experts.bimanual_grasp.BimanualGraspExpert`,
:mod:`~roboassist_vla.data.experts.bimanual_place`) and the envs' two-hand held start
(:mod:`~roboassist_vla.envs.two_hand_start`), which establishes the grasp the skill ends in.

Why hands under the box's handles (measured on seeds 0-9): palms squeezing the handles' outer faces
(1.2 cm tall) held the 1.1 kg box only by friction at the handles' corners; the wrists yielded ~0.1 rad
under the squeeze, the box pivoted about one corner of each handle (30-46 deg) and slid 5 cm down the
palms, none of 6 lifts reaching 12 cm. Carried on the palms, the box is held by its weight, not by
friction. The palms stay level: pointing the fingers 0.25 rad down (more reach, per the IK) tilted the
support and the box slid off the fingers (1 of 8 hard seeds held, against 4 level). The 0.35 kg drape
has no handles but flat 3.5 cm end faces: the squeeze holds it (see its style's comment).

Poses are in the robot (pelvis) frame (:mod:`~roboassist_vla.control.robot_frame`). Both objects are
symmetric under a half turn, so each palm takes the end on its own side. Lengths in metres, angles in
radians.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mink
import numpy as np

SIDES = ("left", "right")


# BimanualGraspStyle.grip: palms up under end handles, or palms facing each other on the end faces.
GRIPS = ("handles", "ends")


@dataclass(frozen=True)
class BimanualGraspStyle:
    """Where the two palms hold a two-handed object, in its frame (x along the axis through its two
    ends, y across, z up), and how (``grip``):

    - ``"handles"`` (the aluminium box): palms up, each under an end handle, fingers along y; the palm
      slides in ``below`` the handle and rises ``press`` against it while the fingers curl.
    - ``"ends"`` (the surgical drape): palms facing each other, fingers along y, thumbs up, each palm on
      an end face; the palms squeeze ``squeeze`` m inward while the hands take their closed shape.

    Attributes:
        grip: ``"handles"`` or ``"ends"``.
        end_face: distance from the object's origin to each end face (under the handles) along x, m.
        handle_bottom: (handles) height of the handles' undersides above the object's origin, m.
        handle_half_width: (handles) half the handles' extent along y, m.
        palm_height: (ends) height of the palm site (the middle of the palm's width) above the
            object's origin, m.
        palm_along: (ends) the palm site's offset along y from the object's origin, m.
        clearance: gap between the palm and the end face (the palm's inner edge for ``handles``, its
            surface for ``ends``) and between the curled fingers and the handle's front end, m.
        below: (handles) how far under the handle the palm slides in before it rises to it, m (at
            1.2 cm the palms of seeds 7 and 15, a few mm higher than commanded, caught the handles'
            outer faces and the box dropped after the lift: 48/50 held; at 1.8 cm, 50/50).
        pregrasp: how far outside its grasp spot each palm waits before the approach, m.
        press: (handles) how far above the handle's underside the palm is raised while the fingers
            close, m (the arm's joint PD turns it into a force; it keeps the palm on the handle).
        squeeze: (ends) how far inside its end face each palm surface is driven while the fingers
            close, m (the joint PD turns it into the squeeze).
        preshape: hand shape held from the start until closing, fractions (thumb yaw, thumb flex, index,
            middle, ring, little). For the box: the thumb opposed and flexed, a post over the palm's
            middle just outside the handle's outer face (the claw pinch's thumb); left in the palm
            plane, the 9.5 cm thumb points out past the palm and met a distractor beside the box
            (seed 20).
        closed: the closed hand shape, fractions (for the box the fingers curl up in front of the
            handle's front end).
        lift: how far to lift, m.
        lift_speed: the palms' speed while lifting, m/s (scaled by the episode's speed factor).
        jitter: max grasp-point noise per axis (along x, along y, up), m.
    """

    grip: str = "handles"
    end_face: float = 0.15
    handle_bottom: float = 0.024
    handle_half_width: float = 0.04
    palm_height: float = 0.0
    palm_along: float = 0.0
    clearance: float = 0.004
    below: float = 0.018
    pregrasp: float = 0.03
    press: float = 0.01
    squeeze: float = 0.0
    preshape: tuple[float, float, float, float, float, float] = (1.0, 1.0, 0.0, 0.0, 0.0, 0.0)
    closed: tuple[float, float, float, float, float, float] = (1.0, 1.0, 0.5, 0.5, 0.5, 0.5)
    lift: float = 0.15
    lift_speed: float = 0.1
    jitter: tuple[float, float, float] = (0.003, 0.003, 0.002)

    def __post_init__(self) -> None:
        if self.grip not in GRIPS:
            raise ValueError(f"style.grip={self.grip!r}: one of {GRIPS}")


BIMANUAL_STYLES: dict[str, BimanualGraspStyle] = {
    "aluminum_box": BimanualGraspStyle(),
    # Why these numbers (measured on seeds 0, 3, 10, 13, full lift and a 3 s hold): each palm touched its
    # end face at one point only, near the palm's heel (its wrist yields ~2 deg toe-out and ~1 deg
    # under the squeeze), and the drape turned about the line through the two points, held only by
    # torsional friction: with the palm centred on the face (``palm_along`` 0) the contacts lay 6.3 cm
    # behind the centre of mass, the drape tilted 21-28 deg and sank below 12 cm within 3 s; at 3 cm
    # forward, 9-12 deg; 5 cm, 7-11 deg, held 5 s. A 4 cm squeeze (11 N against 6 N) still tilted
    # 18-20 deg. Lifted 0.15 m the arms sag under the drape to 0.12-0.13 m (0.18 m: 0.15-0.16 m). The
    # IK's pull toward the box's palms-up CARRY_POSTURE helps here too: without it (palm_along 3 cm),
    # 3 of the 4 drapes were not lifted.
    "surgical_drape": BimanualGraspStyle(
        grip="ends",
        end_face=0.125,
        palm_height=0.0225,
        palm_along=0.05,
        below=0.0,
        press=0.0,
        squeeze=0.02,
        preshape=(0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        closed=(0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        lift=0.18,
    ),
}

# The arm posture the IK is pulled toward: the right arm's solution under the right handle (seed 2),
# mirrored for the left. Pulled only toward the seed (the IK's default), the left arm of seed 0 turned
# its palm up with the shoulder yaw (+1.6 rad) instead of the wrist roll, a posture with no reach to
# spare (its palm 0.8-1.6 cm short of the pre-grasp pose). On the 10 hardest seeds the pull turned
# one drop into a hold and the lifts that sagged to 11.1-11.3 cm reached 12 cm.
_CARRY_RIGHT = {"shoulder_pitch": -0.47, "shoulder_roll": -0.04, "shoulder_yaw": -0.67, "elbow": 0.85,
                "wrist_roll": 1.2, "wrist_pitch": 0.27, "wrist_yaw": 0.45}  # fmt: skip
_MIRRORED = {"shoulder_roll", "shoulder_yaw", "wrist_roll", "wrist_yaw"}
CARRY_POSTURE: dict[str, float] = {
    f"{side}_{joint}_joint": (-angle if side == "left" and joint in _MIRRORED else angle)
    for side in SIDES
    for joint, angle in _CARRY_RIGHT.items()
}
POSTURE_COST = 1e-2

# Palm site orientations in the robot frame (wrist frame: fingers +x, palm normal +-y toward the body's
# midline, thumb +z), by grip: "handles": palm up, fingers forward, thumb out to the side (a turn about
# the fingers' axis); "ends": the wrist frame itself, palms facing each other, fingers forward, thumbs up.
PALM_ORIENTATIONS: dict[str, dict[str, mink.SO3]] = {
    "handles": {
        "left": mink.SO3.from_x_radians(-math.pi / 2.0),
        "right": mink.SO3.from_x_radians(math.pi / 2.0),
    },
    "ends": {"left": mink.SO3.identity(), "right": mink.SO3.identity()},
}
# The Inspire palm (9 x 7.2 cm, its site 2 cm off the surface, 3.15 cm behind the finger roots, in the
# middle of the palm's width), m.
_SITE_OFF_SURFACE = 0.02
_SITE_BEHIND_ROOTS = 0.0315
_PALM_HALF_WIDTH = 0.036
_FINGER_RADIUS = 0.008


def handle_axis(obj: mink.SE3) -> tuple[np.ndarray, float]:
    """(unit vector from the object's origin toward its robot-left end, the object's turn from squared
    about z (rad)), robot frame; the object's x axis is its ends' axis (the box's handles), symmetric
    under a half turn."""
    axis = obj.rotation().as_matrix()[:, 0].copy()
    axis[2] = 0.0
    axis /= max(float(np.linalg.norm(axis)), 1e-9)
    if axis[1] < 0.0:
        axis = -axis
    return axis, math.atan2(-axis[0], axis[1])


def grasp_site_offsets(style: BimanualGraspStyle) -> tuple[float, float, float]:
    """(out along the ends' axis, forward, up) from the object's origin to the right palm's site at its
    grasp spot, in the squared object frame, m (the left palm's mirrors it across the middle).

    ``handles``: the palm's inner edge ``clearance`` from the end face, its finger roots ``clearance``
    past the handle's front end, its surface on the handle's underside. ``ends``: the palm's surface
    ``clearance`` outside the end face, its site ``palm_along`` forward and ``palm_height`` up."""
    if style.grip == "handles":
        return (
            style.end_face + _PALM_HALF_WIDTH + style.clearance,
            style.handle_half_width + style.clearance - _SITE_BEHIND_ROOTS + _FINGER_RADIUS,
            style.handle_bottom + _SITE_OFF_SURFACE,
        )
    return (style.end_face + style.clearance - _SITE_OFF_SURFACE, style.palm_along, style.palm_height)


def bimanual_palm_poses(
    style: BimanualGraspStyle,
    obj: mink.SE3,
    out: float = 0.0,
    up: float = 0.0,
    jitter: dict[str, np.ndarray] | None = None,
) -> dict[str, tuple[np.ndarray, mink.SO3]]:
    """Side -> (palm site point, orientation), robot frame, for an object at ``obj``: each palm at its
    grasp spot (:func:`grasp_site_offsets`), ``out`` m further out along the ends' axis and ``up`` m
    higher (negative: inward, below)."""
    toward_left, yaw = handle_axis(obj)
    turn = mink.SO3.from_z_radians(yaw)
    forward = turn.apply(np.array([1.0, 0.0, 0.0]))
    lateral, along, height = grasp_site_offsets(style)
    poses = {}
    for side in SIDES:
        outward = toward_left if side == "left" else -toward_left
        noise = np.zeros(3) if jitter is None else jitter[side]
        point = (
            obj.translation()
            + outward * (lateral + out + noise[0])
            + forward * (along + noise[1])
            + np.array([0.0, 0.0, height + up + noise[2]])
        )
        poses[side] = (point, turn @ PALM_ORIENTATIONS[style.grip][side])
    return poses
