"""How each one-hand object class is grasped: a :class:`GraspStyle` per class (:data:`GRASP_STYLES`).

A style is the palm orientation, the grasp point relative to the object, the pre-grasp offset, the
closed hand shape (fractions of the Inspire hand's servo presets,
:mod:`~roboassist_vla.control.hand_control`); a style may name an ``alternate`` for the object turns
at which the arm cannot reach its palm pose (the thin objects' claw and lateral pinch), chosen once
per episode from the object's yaw (:func:`style_for`). :func:`grasp_palm_pose` turns a style and an
object pose into the palm's grasp pose.

Shared by the grasp skill's expert (:class:`~roboassist_vla.data.experts.grasp.GraspExpert`), the
experts that start from its end (held object, handover, place) and the envs' in-hand starts
(:mod:`~roboassist_vla.envs.in_hand`), which establish the grasp the skill ends in. Poses are in the
robot (pelvis) frame (:mod:`~roboassist_vla.control.robot_frame`); lengths in metres, angles in radians.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any, Literal

import mink
import numpy as np

from roboassist_vla.control.hand_control import FLAT_CLAW, LATERAL_PINCH, PINCH, POWER_GRASP

Palm = Literal["side", "top"]


@dataclass(frozen=True)
class GraspStyle:
    """How to grasp one object class.

    Attributes:
        palm: ``"side"``: fingers forward, palm facing the robot's left (+y), thumb up: a wrap around
            an upright object; ``"top"``: palm down, fingers forward, thumb to the left.
        offset: grasp point (the palm site) relative to ``center``, in the grasp frame
            (robot-frame axes, turned by the object's yaw when ``follow_yaw``), m.
        pregrasp: pre-grasp point relative to the grasp point, grasp frame, m.
        closed: closed hand shape, fractions of each servo's range (thumb yaw, thumb flex, index,
            middle, ring, little).
        preshape: hand shape held from the start until closing (e.g. the thumb swung out), fractions.
        center: the point of the object the grasp is placed about, object frame, m (its origin by default;
            the centre of mass of an object heavier at one end, so that it does not tip in the grasp).
        follow_yaw: turn the grasp frame (and the palm) with the object's yaw, modulo ``yaw_period``.
        yaw_period: the object's symmetry period about z, rad (pi: a box or a bar).
        palm_yaw: extra turn of the palm about the vertical, rad.
        yaw_center: with ``follow_yaw``, the palm's turn is the one of the symmetric turns within
            ``yaw_period / 2`` of this (rad, robot frame; ``None``: ``palm_yaw``): where the arm reaches best.
        tilt: turn of the palm about its width axis (the axis across the four fingers), rad; positive
            points the fingers toward the palm side (a top grasp's fingers down). The palm turns about
            ``center``, so it keeps its place in the palm frame (``offset`` is given untilted).
        roll: turn of the palm about the fingers' axis, rad; positive lowers the thumb side. Like ``tilt``,
            the palm turns about ``center``.
        reach: the grasp frame yaws (rad, robot frame; ``(low, high)``) where the arm reaches this grasp;
            ``None``: every yaw. Outside it the episode uses ``alternate``.
        alternate: the grasp for the object turns whose grasp frame falls outside ``reach``.
        squeeze: while closing, the palm moves this far from the grasp point (grasp frame, m): pressing
            the object against the closing fingers.
        lift: how far to lift, m.
        hold_closure: the fraction of the closing motion (preshape -> closed) kept once the object is
            lifted (``lift`` and ``hold``): a pinch closed all the way squeezes a thin object out of
            the fingertips within ~0.5 s of the lift.
        jitter: max grasp-point noise per grasp-frame axis, m (a pinch from the table has little
            height to spare).
    """

    palm: Palm
    offset: tuple[float, float, float]
    pregrasp: tuple[float, float, float]
    closed: tuple[float, float, float, float, float, float]
    preshape: tuple[float, float, float, float, float, float] = (0.0,) * 6
    center: tuple[float, float, float] = (0.0, 0.0, 0.0)
    follow_yaw: bool = False
    yaw_period: float = math.pi
    palm_yaw: float = 0.0
    yaw_center: float | None = None
    tilt: float = 0.0
    roll: float = 0.0
    reach: tuple[float, float] | None = None
    alternate: GraspStyle | None = None
    squeeze: tuple[float, float, float] = (0.0, 0.0, 0.0)
    lift: float = 0.12
    hold_closure: float = 1.0
    jitter: tuple[float, float, float] = (0.004, 0.004, 0.004)


_WRAP = POWER_GRASP.fractions  # four fingers round an upright object, thumb in the palm plane
_PINCH = PINCH.fractions  # claw: the opposed thumb a post under the palm, index and middle curl onto it
_CLAW_PRE = (*PINCH.fractions[:2], 0.0, 0.0, 0.0, 0.0)  # the thumb post set before the descent, fingers open
_SIDE_PRE = (0.0, -0.09, 0.0)  # slide in from the robot's right, at grasp height
_TOP_PRE = (0.0, 0.0, 0.08)  # descend from above
_SQUEEZE = (0.0, 0.01, 0.0)
_FLAT_JITTER = (0.004, 0.004, 0.001)  # a pinch from the table has ~1 mm of height to spare
_LATERAL = LATERAL_PINCH.fractions
_LATERAL_PRE = (0.9, 0.0, *LATERAL_PINCH.fractions[2:])  # wall and roof set, the thumb swung down beside
_PRESS_DOWN = (0.0, 0.0, -0.006)  # the pinching fingertips pressed onto the table while they close
_CLAW_REACH = (math.radians(-35.0), math.radians(50.0))

# Measured on seeds 0-5 (bench/experts.py for the 50-seed numbers): a plain wrap lets the curling
# fingers push the object back along the palm and out (1-2/6); pressing the palm 1 cm into the object
# while the fingers close (``squeeze``) holds it through the lift. The wrap height is set by the arm's
# reach: the station puts the objects at the edge of the right arm's workspace, where a level palm at
# 5 cm above the table is 3-5 cm out of the IK's reach (the palm then stops short and the lift drags
# the object out); 2-4 cm higher the pose is reachable (bottle 3/6 -> 5/6, cup 4/6 on seeds 0-5).
#
# Claw pinch (syringe, instrument): palm level and down, the object across the palm 4.2 cm in front of
# the palm site (the thumb post's tip is at 2.1 cm), its origin put so that the 9 mm thumb tip (2.1 cm
# below the site) clears the table by ~1 mm; index and middle then reach the table and sweep onto the
# object (a thumb post 8 mm deeper left the fingers passing over the 8 mm instrument: 0/5). Only one palm
# turn per object turn pinches it, so the grasp frame turns a half turn with the object; the right arm
# reaches a level palm turned only -60..+35 deg from straight ahead (IK scan at the spawn point), hence
# ``yaw_center``, and the other ~half of the object turns are out of reach (the main failure). Tilting
# the fingers down (``tilt`` 0.6) widens that window by ~30 deg, but the index then sweeps above the
# object (syringe 0/8 on seeds 0-7 against 5/8 level).
#
# Measured on the 50 benchmark seeds (object turn mod 180 deg, robot frame; bench/experts.py seeds): the
# claw pinches the syringe at turns -90..-30 and 51..90 deg (grasp frame -40..+60 deg) and nothing between
# (0/19). The lateral pinch (``LATERAL_PINCH``: the object ALONG the fingers under the palm, 2.9 cm
# thumbward of the palm site, 3.1 cm below it; an index roof above it, a middle/ring wall on one side, the
# thumb flexing across on the other) is reached with the fingers heading along the object, i.e. at the
# turns the claw misses: syringe 25/25 at turns -38..+51 deg, 0/25 outside. ``_CLAW_REACH`` splits the
# turns between the two in their overlap. Without ``_PRESS_DOWN`` the palm stopped ~7 mm high at turns of
# 25-32 deg and the thumb swept over the syringe (17/19). The thumb at full yaw sweeps ~1 cm above the
# table, over the 8 mm instrument (0/19); rolling the palm thumb side down (``roll`` 0.15) and pressing
# down: 25/25 (either alone: 0/8, 0/12). Both objects are heavier at the handle end (centre of mass 15 /
# 18 mm behind the origin, MuJoCo's body_ipos): placing the claw about it (``center``) with the press
# stops the tipping out of the grasp that made most claw failures (instrument 5/12 -> 9/12 on claw seeds
# 0-24, syringe 23/25 claw).
# yaw_center: about the middle of the lateral pinch's reach.
#
# Held after the lift (GraspEnv counts the lift itself as success; the object still held 1.5 s later,
# seeds 0-11): closed all the way, the contacts sit at the friction cone's edge and the object slides
# out (syringe claw 2/6, syringe lateral 0/6, instrument lateral 2/8); with the thumb's flex (lateral)
# or the fingers' curl (syringe claw) eased to 70% of the closing motion once lifted: 5/6, 5/6, 6/6
# (bench/experts.py, seeds 0-49: syringe 22 -> 43/50, instrument 8 -> 25/50 still held). The
# instrument's flat claw lets go either way (0/6; eased, it does not lift), see the [K] issue.
_HOLD_EASED = 0.7
_SYRINGE_LATERAL = GraspStyle("top", (-0.04, -0.029, 0.031), _TOP_PRE, _LATERAL, preshape=_LATERAL_PRE,
                              follow_yaw=True, yaw_center=0.2, squeeze=_PRESS_DOWN, hold_closure=_HOLD_EASED,
                              jitter=_FLAT_JITTER)  # fmt: skip
_INSTRUMENT_LATERAL = replace(_SYRINGE_LATERAL, offset=(-0.04, -0.029, 0.030), roll=0.15)
# Cup (bench/experts.py, 50 seeds): wrapped 1.5 cm above its origin (5.5 cm above the table) 42-43/50: 3
# cups at the spawn region's far right corner are out of the arm's reach that low (the pre-grasp stalls
# 5-7 cm high), 3 slide back out of the closing wrap, 1 is pressed into a distractor bottle; 1 cm higher
# 48/50 (left: one out of reach, the distractor), 1.5 cm higher the same; 2.5 cm higher the grip slips.
# The one-hand classes (the edge grasp and the two-hand classes have their own styles; gauze's entry here
# is its top palm pose and pinch, which its edge grasp's hand shapes and its in-hand start use).
GRASP_STYLES: dict[str, GraspStyle] = {
    "bottle": GraspStyle("side", (-0.01, -0.012, 0.02), _SIDE_PRE, _WRAP, squeeze=_SQUEEZE),
    "blue_capped_cup": GraspStyle("side", (-0.01, -0.014, 0.025), _SIDE_PRE, _WRAP, squeeze=_SQUEEZE),
    "surgical_instrument": GraspStyle("top", (-0.042, -0.018, 0.0265), _TOP_PRE, FLAT_CLAW.fractions,
                                      preshape=_CLAW_PRE, center=(-0.018, 0.0, 0.0), follow_yaw=True,
                                      palm_yaw=math.pi / 2, yaw_center=-0.26, reach=_CLAW_REACH,
                                      alternate=_INSTRUMENT_LATERAL, squeeze=_PRESS_DOWN,
                                      jitter=_FLAT_JITTER),
    "syringe": GraspStyle("top", (-0.042, -0.018, 0.0225), _TOP_PRE, _PINCH, preshape=_CLAW_PRE,
                          center=(-0.015, 0.0, 0.0), follow_yaw=True, palm_yaw=math.pi / 2, yaw_center=-0.26,
                          reach=_CLAW_REACH, alternate=_SYRINGE_LATERAL, squeeze=_PRESS_DOWN,
                          hold_closure=_HOLD_EASED, jitter=_FLAT_JITTER),
    "gauze": GraspStyle("top", (-0.015, -0.012, 0.035), _TOP_PRE, _PINCH, follow_yaw=True,
                        yaw_period=math.pi / 2),
}  # fmt: skip

# Palm site orientations in the robot frame (wrist frame: fingers +x, palm normal +y, thumb +z).
_SIDE = mink.SO3.identity()
_TOP = mink.SO3.from_x_radians(-math.pi / 2.0)  # palm normal -> -z, thumb -> +y


def grasp_frame_yaw(style: GraspStyle, obj: mink.SE3) -> float:
    """Yaw (rad, robot frame) of ``style``'s grasp frame for an object at ``obj`` (robot frame): the palm's
    turn about the vertical, the fingers' heading of a top grasp."""
    frame_yaw = style.palm_yaw
    if style.follow_yaw:
        rot = obj.rotation().as_matrix()
        center = style.palm_yaw if style.yaw_center is None else style.yaw_center
        period = style.yaw_period
        frame_yaw += math.atan2(rot[1, 0], rot[0, 0]) - center
        frame_yaw = center + (frame_yaw + period / 2.0) % period - period / 2.0  # the turn nearest center
    return frame_yaw


def style_for(style: GraspStyle, obj: mink.SE3) -> GraspStyle:
    """The grasp of an object at ``obj`` (robot frame): ``style`` where its grasp frame is within its
    ``reach``, else its ``alternate`` (chosen the same way, so alternates can chain)."""
    if style.reach is None or style.alternate is None:
        return style
    low, high = style.reach
    return style if low <= grasp_frame_yaw(style, obj) <= high else style_for(style.alternate, obj)


def grasp_palm_pose(
    style: GraspStyle, obj: mink.SE3, jitter: np.ndarray | None = None
) -> tuple[np.ndarray, mink.SO3, mink.SO3]:
    """(grasp point, palm site orientation, grasp frame) of ``style`` for an object at ``obj``.

    ``obj`` is the object's pose in the robot (pelvis) frame; the results are in that frame (point in
    m). ``jitter`` (m, grasp frame) is added to the style's offset. ``style`` is used as given (its
    ``alternate`` is :func:`style_for`'s business).
    """
    frame = mink.SO3.from_z_radians(grasp_frame_yaw(style, obj))
    base = _SIDE if style.palm == "side" else _TOP
    tilt = base @ mink.SO3.from_z_radians(style.tilt) @ base.inverse()  # in the grasp frame
    turn = mink.SO3.from_x_radians(-style.roll) @ tilt  # the thumb side (+y) down for a positive roll
    offset = np.asarray(style.offset, dtype=float) + (0.0 if jitter is None else np.asarray(jitter))
    point = obj.translation() + obj.rotation().apply(np.asarray(style.center, dtype=float))
    return point + (frame @ turn).apply(offset), frame @ turn @ base, frame


def with_style(expert_class: str, **changes: Any) -> GraspStyle:
    """The class's style with some fields replaced (for experiments and tests)."""
    return replace(GRASP_STYLES[expert_class], **changes)
