"""The two-hand handover expert for a two-hand class in :class:`~roboassist_vla.envs.tasks.HandoverEnv`
(the aluminium box, the surgical drape: carried in both hands from the start,
:mod:`roboassist_vla.envs.two_hand_start`), and :func:`handover_expert`, the handover expert per class.

Both palms carry the object over the surgeon's two hands, held out palm-up side by side
(:func:`~roboassist_vla.sim.scene.surgeon.receiving_pose`), lower it onto them, let go and retract. The
arms move as in :class:`~roboassist_vla.data.experts.bimanual_place.BimanualPlaceExpert` (one Cartesian
controller for both palms, the start's closed grasp kept in the arms' tracking error, the same release
and withdrawal); the surgeon's palms are read as by the one-hand
:class:`~roboassist_vla.data.experts.handover.HandoverExpert` (one
:class:`~roboassist_vla.data.experts.palm_tracker.PalmTracker` per hand: the pair is *offered* when both
are, *withdrawn* when either is), with its hold-back and going back:

1. ``approach``: the object back toward the robot at its height, to below the standoff (already while
   the palms are being held out: away from the surgeon), then, once they are offered, up to the
   standoff (:attr:`BimanualHandoverExpert.RISE_BELOW`): the standoff lies
   :attr:`BimanualHandoverExpert.WAIT_DISTANCE` short of the palms' midpoint on the robot's side and
   :attr:`BimanualHandoverExpert.OVER_CLEARANCE` above their surfaces, so that the 18 cm deep object
   rises in front of the surgeon's fingertips, not under them.
2. ``wait``: there, until the palms are offered, plus a seeded dwell.
3. ``over``: along the corridor to above the palms' midpoint, at that height.
4. ``lower``: straight down onto the palms; the phase ends once both of the surgeon's hands touch it.
5. ``release``: only while the palms are offered: the box's palms go down out from under its handles,
   the drape's palms apart, the fingers open.
6. ``withdraw``: the palms out along the object's ends' axis.
7. ``retract``: the palms up and back along the corridor; then ``done``, holding the last command.

A withdrawal during ``over`` or ``lower`` sends the expert back to ``wait``. Goals follow the live palms
in phases 1-4: each step the palm goals are the phase's starting goals moved by how far the object's
target is from where the object was when the phase started (re-aiming from the object's measured pose
every step would add the arms' sag under the load to the goal each time). Lengths in metres, times in
control steps, robot frame (:mod:`~roboassist_vla.control.robot_frame`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from roboassist_vla.control import PalmTarget
from roboassist_vla.control.robot_frame import in_robot_frame, robot_frame_pose
from roboassist_vla.data.experts.arm_script import GraspTiming
from roboassist_vla.data.experts.base import ScriptedExpert
from roboassist_vla.data.experts.bimanual_place import BimanualPlaceExpert
from roboassist_vla.data.experts.handover import (
    HandoverExpert,
    corridor_toward_robot,
    read_surgeon_palm,
    rise_first,
)
from roboassist_vla.data.experts.palm_tracker import PalmOffer, PalmTracker
from roboassist_vla.grasping.bimanual_styles import CARRY_POSTURE, SIDES

if TYPE_CHECKING:
    from roboassist_vla.envs.tasks import HandoverEnv


# The arm posture the IK is pulled toward: the carry posture with the elbows out. Raised to the
# surgeon's palms and reaching over them, the carry posture's elbows came in against the object's near
# face (the box's and the drape's), pushed it about in the hands and, after the release, off the palms.
# Drape, seeds 0-9, still handed over after the retract: 3/10 with the carry posture, 5/10 at 0.35 rad,
# 7/10 at 0.6, 3/10 at 0.9 (the arms then lost reach over the palms).
HANDOVER_ELBOWS_OUT = 0.6  # rad of shoulder roll away from the body, each side
HANDOVER_POSTURE: dict[str, float] = {
    **CARRY_POSTURE,
    "left_shoulder_roll_joint": CARRY_POSTURE["left_shoulder_roll_joint"] + HANDOVER_ELBOWS_OUT,
    "right_shoulder_roll_joint": CARRY_POSTURE["right_shoulder_roll_joint"] - HANDOVER_ELBOWS_OUT,
}


class BimanualHandoverExpert(BimanualPlaceExpert):
    """Scripted two-hand handover of ``env.held`` in a :class:`HandoverEnv` of a two-hand class.

    Args:
        env: the environment the expert drives (a two-hand start, ``env.two_hand``).
        timing: speeds and durations (:class:`GraspTiming`).
        offer: when a surgeon's palm counts as offered (:class:`PalmOffer`).
    """

    phases = ("approach", "wait", "over", "lower", "release", "withdraw", "retract")
    # Phases whose goal follows the live palms: re-aimed every control step.
    TRACKING = ("approach", "wait", "over", "lower")
    # The standoff, m short of the palms' midpoint along the corridor: the object's far face (9.3 cm from
    # its middle) stays ~3.3 cm short of the surgeon's curled fingertips (their lip 7.3 cm from the palm
    # centre at its outer ends) while it rises in front of them, less the palms' 2-3 cm forward drift on
    # the way up. The arms reach no higher this close to the body (IK, box held at 0.42 m above the
    # pelvis: 0.4 cm short 0.25 m ahead, 1.6 cm short 0.22 m ahead).
    WAIT_DISTANCE = 0.2
    # m between the object's underside and the surgeon's palm surfaces while moving over them, by class:
    # clear of the curled fingertips' lip (1.9 cm above the palm). The squeezed drape hangs nose-down by
    # 7-11 deg (its far lower edge ~1.5 cm below its middle's underside): at 4 cm that edge caught the
    # lips, and the drape rode up out of the palms (seed 3).
    OVER_CLEARANCE: ClassVar[dict[str, float]] = {"aluminum_box": 0.04, "surgical_drape": 0.065}
    # The approach pulls the object back to below the standoff first, then lifts it (rising on the
    # diagonal, the box's far top edge met the surgeon's fingertips from below): while it is more than
    # RISE_BELOW (m) below the standoff and more than RISE_ALIGN (m) off it horizontally.
    RISE_BELOW = 0.03
    RISE_ALIGN = 0.02
    # m/s of the approach, by class. Pulled back and raised at 0.3 m/s the squeezed drape turned nose-down
    # in the palms by 20-29 deg (4 deg at the start), its far edge then 4-5 cm low, under the fingertips'
    # lip; at 0.12 m/s it stays within ~10 deg.
    APPROACH_SPEED: ClassVar[dict[str, float]] = {"aluminum_box": 0.3, "surgical_drape": 0.12}
    # m below the palm surfaces the object is aimed at in ``lower``: the surgeon's hands stop it first.
    LOWER_PRESS = 0.02
    TOUCH_STEPS = 2  # control steps both hands must have touched the object before the release
    # m back along the corridor and up while retracting, the palm sites 5 cm out beyond the ends after
    # the withdrawal (at 0.1 m back and 0.08 m up, box seed 2's palms ended back within the predicate's
    # RETRACT_CLEARANCE as the box settled on the surgeon's palms).
    BACK_OUT = 0.15
    RETRACT_UP = 0.1
    APPROACH_STEPS = 90  # the approach's time limit, from when it starts to move (as the one-hand's)
    WAIT_EXTRA = (0, 7)  # seeded extra dwell in ``wait`` (min, max), steps
    ARRIVE_STEPS = 10  # see :meth:`_arrived`

    def __init__(
        self, env: HandoverEnv, timing: GraspTiming | None = None, offer: PalmOffer | None = None
    ) -> None:
        self.trackers = {side: PalmTracker(offer) for side in SIDES}
        super().__init__(env, timing)  # type: ignore[arg-type]
        self.ik.rest_pose = dict(HANDOVER_POSTURE)

    def _on_reset(self) -> None:
        super()._on_reset()
        self._wait_extra = int(self.rng.integers(self.WAIT_EXTRA[0], self.WAIT_EXTRA[1] + 1))
        self._touch_steps = 0
        self._at_goal_steps = 0
        self._rising = False  # the approach's second leg, up to the standoff, has begun
        self._last_action: np.ndarray | None = None
        self._reference: tuple[dict[str, tuple[np.ndarray, np.ndarray]], np.ndarray] | None = None
        for tracker in self.trackers.values():
            tracker.reset()

    # ------------------------------------------------------------------------------------ the palms
    @property
    def offered(self) -> bool:
        return all(t.offered for t in self.trackers.values())

    @property
    def withdrawn(self) -> bool:
        return any(t.withdrawn for t in self.trackers.values())

    @property
    def holding_back(self) -> bool:
        """Until the palms have first been offered the approach only pulls the object back toward the
        robot, away from the surgeon, at its height (the one-hand expert's
        :attr:`~HandoverExpert.holding_back` keeps the arm still: its way to the standoff leads toward
        the hand); the rise to the standoff waits for the offer."""
        return self.phase == "approach" and any(t.last_offered is None for t in self.trackers.values())

    def surgeon_palms(self) -> np.ndarray:
        """The midpoint of the surgeon's palm surface centres, robot frame: live while offered, else
        where they were last offered, else the zone's centre (where they will be)."""
        points = []
        for tracker in self.trackers.values():
            if self.offered and tracker.position is not None:
                points.append(tracker.position)
            elif tracker.last_offered is not None:
                points.append(tracker.last_offered)
        world = np.mean(points, axis=0) if len(points) == len(SIDES) else np.asarray(self.env.zone.center)
        return robot_frame_pose(self.env.data).inverse().apply(np.asarray(world, dtype=float))

    def surgeon_touches(self) -> bool:
        """Both of the surgeon's hands touch the object (privileged contact state)."""
        _, geoms = self.env.object_ids(self.env.held)
        return all(self.env.surgeon.hand_contact(self.env.data, geoms, side) for side in SIDES)

    # ------------------------------------------------------------------------------------ goals
    def object_point(self, height: float, back: float = 0.0) -> np.ndarray:
        """The object's origin with its underside ``height`` above the palms' midpoint, ``back`` along
        the corridor toward the robot (robot frame, m)."""
        rest = self.env.scene.objects[self.env.held].cls.rest_height
        toward = corridor_toward_robot(self.env)
        return self.surgeon_palms() + toward * back + np.array([0.0, 0.0, rest + height])

    def _move_object_to(self, info: dict[str, Any], target: np.ndarray) -> None:
        """Both palm goals moved from the phase's starting goals by the object's way to ``target``."""
        qpos = self._commanded_qpos()
        if self._reference is None:  # the phase's start: the commanded palms and the object, now
            palms = {}
            for side in SIDES:
                pose = self.ik.palm_pose(qpos, side)  # type: ignore[arg-type]
                palms[side] = (pose.translation(), pose.rotation().wxyz)
            obj = in_robot_frame(self.env.data, info["object_poses"][self.env.held]).translation()
            self._reference = (palms, obj)
        palms, obj = self._reference
        shift = np.asarray(target, dtype=float) - obj
        for side, (point, wxyz) in palms.items():
            target_pose = PalmTarget(side, tuple((point + shift).tolist()), tuple(wxyz.tolist()))  # type: ignore[arg-type]
            self.arm.set_goal(qpos, target_pose)

    def _set_goal(self, info: dict[str, Any]) -> None:
        phase = self.phase
        if phase in self.TRACKING:
            self.arm.cfg.max_speed = self.timing.speed * self._speed_scale
            if phase in ("approach", "wait"):
                now = in_robot_frame(self.env.data, info["object_poses"][self.env.held]).translation()
                standoff = self.object_point(self.OVER_CLEARANCE[self.env.held], self.WAIT_DISTANCE)
                goal = (
                    standoff if self._rising else rise_first(now, standoff, self.RISE_BELOW, self.RISE_ALIGN)
                )
                if goal is standoff and self.holding_back:
                    return  # pulled back below the standoff: the rise waits for the offered palms
                # Once rising, it stays on the standoff: the loaded palms drift 2-3 cm forward on the
                # way up, and going back to the first leg there stopped the rise at that height.
                self._rising = goal is standoff
                self.arm.cfg.max_speed = self.APPROACH_SPEED[self.env.held] * self._speed_scale
                self._move_object_to(info, goal)
            elif phase == "over":
                self._move_object_to(info, self.object_point(self.OVER_CLEARANCE[self.env.held]))
            else:
                self.arm.cfg.max_speed = self.style.lift_speed * self._speed_scale
                self._move_object_to(info, self.object_point(-self.LOWER_PRESS))
            self._goal_set = True
        elif phase == "release" and not self.offered:
            self._goal_set = False  # the release waits for the palms (the fingers stay closed)
        elif phase == "retract":
            toward = corridor_toward_robot(self.env) * self.BACK_OUT
            qpos = self._commanded_qpos()
            self.arm.cfg.max_speed = self.timing.speed * self._speed_scale
            for side in SIDES:
                self.arm.move_by(qpos, side, toward + np.array([0.0, 0.0, self.RETRACT_UP]))  # type: ignore[arg-type]
            self._goal_set = True
        else:  # release, withdraw: as the two-hand place
            super()._set_goal(info)

    # ------------------------------------------------------------------------------------ control
    def _enter(self, phase: str) -> None:
        """Go (back) to ``phase``: its goal is set afresh, its step count starts again."""
        self.phase, self.steps_in_phase, self._goal_set = phase, 0, False
        self._reference, self._at_goal_steps = None, 0

    def advance(self) -> None:
        super().advance()
        self._goal_set, self._reference, self._at_goal_steps = False, None, 0

    def act(self, obs: dict[str, Any], info: dict[str, Any]) -> np.ndarray:
        if self.done and self._last_action is not None:
            # Retracted: hold the last command. Left stepping, the IK swung the right arm back onto the
            # delivered drape within 11 steps (seed 23: its palm 15 cm from it to 4.5 cm in 5 steps).
            return self._last_action
        self._last_action = self._act(obs, info)
        return self._last_action

    def _act(self, obs: dict[str, Any], info: dict[str, Any]) -> np.ndarray:
        for side, tracker in self.trackers.items():
            read_surgeon_palm(self.env, side, tracker)
        if self.phase in ("over", "lower") and self.withdrawn:
            self._enter("wait")
        if self.holding_back:
            self.steps_in_phase = 0  # the approach's time limit runs from when it starts to move
        if self.phase in self.TRACKING:
            self._goal_set = False  # re-aim at the live palms this step
        if self.phase == "release" and not self.offered:
            self.steps_in_phase = -1  # held closed where it is: the opening starts when offered again
        return super().act(obs, info)

    def _arrived(self) -> bool:
        """:meth:`_reached`, or the commanded poses have been at their goals for :attr:`ARRIVE_STEPS`:
        near the top of the arms' reach the loaded palms stop up to ~1 cm short and never stand still
        to the two-hand place's measure (measured: the approach then ran to its time limit)."""
        at_goal = all(self.arm.at_goal(s, tolerance=1e-3) for s in SIDES)  # type: ignore[arg-type]
        self._at_goal_steps = self._at_goal_steps + 1 if at_goal else 0
        return self._reached() or self._at_goal_steps >= self.ARRIVE_STEPS

    def _maybe_advance(self) -> None:
        n, phase = self.steps_in_phase, self.phase
        if phase in ("approach", "over"):
            if self.holding_back:
                return
            limit = self.APPROACH_STEPS if phase == "approach" else self.timing.max_phase_steps
            if (self._arrived() and n >= self._dwell) or n >= limit:
                self.advance()
            return
        if phase == "wait":
            self._palm_error()  # keeps the stillness count current
            if self.offered and n >= self._dwell + self._wait_extra:
                self.advance()
            return
        if phase == "lower":
            self._touch_steps = self._touch_steps + 1 if self.surgeon_touches() else 0
            self._palm_error()
            if self._touch_steps >= self.TOUCH_STEPS or n >= self.timing.max_phase_steps:
                self.advance()
            return
        super()._maybe_advance()


def handover_expert(env: HandoverEnv) -> ScriptedExpert:
    """The scripted handover expert for ``env.held``, bound to ``env``: :class:`BimanualHandoverExpert`
    for a two-hand class, :class:`HandoverExpert` otherwise."""
    return BimanualHandoverExpert(env) if env.two_hand else HandoverExpert(env)
