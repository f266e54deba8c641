"""The handover expert for :class:`~roboassist_vla.envs.tasks.HandoverEnv`: deliver the held object into
the surgeon's extended hand, entering Ω_op only through the handover corridor.

The expert is closed-loop on the surgeon's receiving palm: each control step it reads the palm's
live pose (as a perception channel gives it, :class:`~.palm_tracker.PalmTracker`) and re-aims the
current phase's goal at it. It moves in only while the palm is *offered* (held out in the handover
zone, level and still), backs off when the palm is withdrawn (moves, tilts or leaves the zone), and
never times its motion against the surgeon's script: a pause or slowdown imposed from outside
(L2 holding the handover back, avoidance moving the hand elsewhere) is resumed from wherever the
hand is, toward wherever the palm is then.

Phases (on :class:`~roboassist_vla.data.experts.held_object.HeldObjectExpert`):

1. ``approach``: the object to a standoff point on the corridor's axis, :attr:`HandoverExpert.WAIT_DISTANCE`
   short of the palm on the robot's side, above palm height (the palm's live pose once offered, else
   where it was last offered, else the zone's centre, where it will be); held back in the carry pose
   until the palm is first offered; an object on the open palm first goes to below the standoff, then
   straight up (:attr:`HandoverExpert.RISE_BELOW`).
2. ``wait``: there, until the palm is offered, plus a seeded dwell.
3. ``over``: along the corridor to above the live palm, at the waiting height (clear of the curled
   fingertips at the palm's end: a horizontal sweep into the hand knocks an upright object over).
4. ``present``: straight down into the hand: a grasped object onto the surgeon's palm (the phase ends
   as soon as the surgeon's hand touches it, "the surgeon holds it"); an object lying on the robot's
   open palm to just above the surgeon's palm.
5. ``release``: the grasp opens, or the palm tips the object onto the surgeon's palm; only while the
   palm is offered (the opening, or the tip, holds where it is otherwise).
6. ``lay`` (only an object of :data:`LAID_CLASSES`, on the open palm): the tipped palm first moves out
   sideways, away from the tip, at its height (see below).
7. ``retract``: the hand backs off the object, up and back out along the corridor (a tipped palm as it
   is); then ``done``.

Going back: a palm withdrawn during ``over`` or ``present`` sends the expert back to ``wait`` (the
standoff); in ``present``, an object that has been moved off the palm's vertical (an avoidance
moved the hand) goes back to ``over`` and comes down again.

With an object on the open palm, ``over`` and ``present`` also end when the palm stalls short of its
goal (the palm-up arm at the edge of its reach): waiting out the phase's time limit there only spends
the episode's budget (measured: the present phase of those starts mostly timed out).

A grasped class of :data:`LYING_CLASSES` (the bottle and the cup) is turned during the approach so
that it lies across the surgeon's palm (its axis along the hand's width, the robot's palm facing down
over it), as a nurse hands a bottle; lying, it rolls against the curled fingertips on the palm and
stays there. (Measured before the surgeon's forearm was shortened to end at the wrist: upright, the
66-70 mm base bridged the ~45 mm flat between the forearm's end and the fingertips and tipped over.)

A palm-start class as wide as the surgeon's palm (:data:`LAID_CLASSES`, the 10 cm gauze on the 9 cm
palm) is not thrown by the tip: its lower edge lands on the surgeon's palm first and it stands there on
that edge, leaning on the tipped robot palm. It is therefore aimed near the palm's centre
(:attr:`HandoverExpert.LAID_THROW` instead of :attr:`HandoverExpert.PALM_THROW`), so that edge lands
near the palm's far side, and ``lay`` moves the palm out from under its lean, so it lies back flat
across the palm about that edge. Retracting straight up instead, the palm's friction dragged it upright
(or past upright) and it fell sideways off the palm, over whichever side edge it went.

Targets come from privileged state: the zone (``env.zone``), the surgeon's live palm site and the
object's pose. Lengths in metres.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, ClassVar

import mink
import numpy as np

from roboassist_vla.control.robot_frame import robot_frame_pose
from roboassist_vla.data.experts.held_object import HeldObjectExpert, ReleaseTiming
from roboassist_vla.data.experts.palm_tracker import PalmOffer, PalmTracker
from roboassist_vla.sim.scene.objects import depth_below_origin

if TYPE_CHECKING:
    from roboassist_vla.envs.base import RoboAssistEnv
    from roboassist_vla.envs.tasks import HandoverEnv

# Grasped classes handed lying across the surgeon's palm (see the module doc). Handed upright by this
# expert otherwise unchanged, the cup was delivered in 42/50 seeded episodes (41/50 still held after the
# retract), the bottle in 2/4 (with the forearm that reached over the palm; not re-measured since).
LYING_CLASSES: tuple[str, ...] = ("bottle", "blue_capped_cup")
# Palm-start classes laid on the surgeon's palm on an edge and then laid back flat (see the module doc).
LAID_CLASSES: tuple[str, ...] = ("gauze",)


def corridor_toward_robot(env: RoboAssistEnv) -> np.ndarray:
    """Unit vector along ``env.zone``'s corridor from the zone toward the robot, robot frame."""
    yaw = env.zone.yaw
    world = np.array([math.cos(yaw), math.sin(yaw), 0.0])
    inverse = robot_frame_pose(env.data).inverse()
    rot = inverse.apply(world) - inverse.apply(np.zeros(3))
    return rot / np.linalg.norm(rot)


def read_surgeon_palm(env: RoboAssistEnv, side: str, tracker: PalmTracker) -> None:
    """One perception reading of the surgeon's ``side`` palm into ``tracker`` (the live site pose and
    whether it is inside ``env.zone``; privileged)."""
    site = env.data.site(env.scene.surgeon.palm_sites[side])
    position = np.asarray(site.xpos, dtype=float)
    normal = np.asarray(site.xmat, dtype=float).reshape(3, 3)[:, 0]
    tracker.update(float(env.data.time), position, normal, bool(env.zone.contains(position)))


def rise_first(
    now: np.ndarray, goal: np.ndarray, below: float, align: float, level: float | None = None
) -> np.ndarray:
    """The way up to ``goal`` from an object at ``now`` (robot frame, m) in two legs, level first:
    ``goal``, or, while ``level`` (m, default the object's own height) is more than ``below`` below it
    and the object more than ``align`` off it horizontally, the point of ``goal``'s vertical at
    ``level``."""
    height = float(now[2]) if level is None else level
    off = float(np.linalg.norm(goal[:2] - now[:2]))
    if goal[2] - height > below and off > align:
        return np.array([goal[0], goal[1], height])
    return goal


class HandoverExpert(HeldObjectExpert):
    """Scripted handover of ``env.held`` in a :class:`HandoverEnv`: ``Expert(env)``, ``reset(seed)``,
    ``act(obs, info)``, ``done``."""

    phases = ("approach", "wait", "over", "present", "release", "lay", "retract")
    # Phases whose goal follows the live palm: re-aimed every control step.
    TRACKING = ("approach", "wait", "over", "present")
    # The standoff while waiting: how far short of the palm along the corridor (m) and how high above
    # its surface (object underside, m). At 0.12 m the open palm's fingers touch the hand as it is held
    # out and the arm chatters (e^O). The pelvis is ~0.45 m from the palm: nearer the body (0.28 m
    # back, or 0.15-0.17 m back and higher) the palm-up arm folds until its shoulder meets the torso.
    WAIT_DISTANCE = 0.2
    WAIT_CLEARANCE = 0.1
    # m above the surgeon's palm surface (object underside) when moving in over it: clear of the curled
    # fingertips at the palm's robot-side end (~3 cm high), low enough that the robot's fingers, which
    # point at the surgeon in a side wrap, stay under the surgeon's rising forearm.
    OVER_CLEARANCE = 0.05
    # A grasped object is set down this far short of the palm's centre toward the robot, m: the robot's
    # fingertips beyond it then stay off the surgeon's wrist.
    GRASP_SHORT = 0.0
    # Object underside above the surgeon's palm surface at the release (m), by start kind: a grasp goes
    # down until the surgeon's hand touches it; the robot's palm under a lying object must clear theirs.
    PRESENT_HEIGHT: ClassVar[dict[str, float]] = {"grasp": -0.01, "palm": 0.055}
    # A tipped palm throws the object a few cm toward the robot's midline (+y for the right hand): aim
    # that much to the other side of the surgeon's palm centre, m.
    PALM_THROW = 0.035
    # A laid object (module doc) is aimed this far against the tip from the palm centre, m: the edge it
    # stands on must land on the palm and lie back over it. Gauze, seeds 0-49, still held after the
    # retract: 43/50 at 0 (its edge came down past the palm's far side), 45/50 at 7 mm, 41/50 at 12 mm
    # (it lay back past the near side).
    LAID_THROW = 0.007
    BACK_OUT = 0.1  # m back along the corridor while retracting
    # m the tipped palm moves out sideways in ``lay``, about the reach of the laid object's far side as it
    # lies back (the gauze is 10 cm wide; measured, 8 and 11 cm gave the same outcomes).
    LAY_OUT = 0.08
    # ``lay``'s time limit (control steps): the 8 cm take 8-12 steps at the seeded speeds and the object
    # lies flat within ~10 steps; the arm's goal out there is often out of its reach (waiting out the
    # common limit then cost 2 s).
    LAY_STEPS = 20
    # A lying cylinder of the bottle's or cup's radius (33-39 mm) rests on the surgeon's palm against the
    # fingertips' lip with its axis 10-13 mm from the palm centre toward the fingertips (the robot), m (on
    # the palm it may lie from there to 28-31 mm toward the wrist, where it meets the forearm's end).
    CRADLE_SHIFT = 0.013
    LYING_PRESENT_HEIGHT = 0.008  # m between a lying object and the palm where the grasp opens
    # In ``present``, an object this far (m, horizontally) off the point above the palm goes back to ``over``.
    REAPPROACH_OFFSET = 0.03
    # The approach's time limit (control steps): from the carry pose the palm-up arm rises ~0.35 m to
    # the standoff, ~1.4 s at the nominal 0.25 m/s, up to 1.8 s at the slowest seeded speed.
    APPROACH_STEPS = 90
    # An object lying on the open palm more than RISE_BELOW (m) below its standoff first goes to the
    # standoff's horizontal position at its own height, then straight up: the flat fingers reach ~0.1 m
    # past the object toward the surgeon, and rising on the diagonal from the low carry pose (the arm
    # holds back there until the palm is offered) hooks them under the surgeon's curled fingertips
    # (measured: 2/18 palm-start handovers delivered that way, L3 off, e^F latches with L3 on). Once
    # within RISE_ALIGN (m) of it horizontally the object goes to the standoff itself.
    RISE_BELOW = 0.03
    RISE_ALIGN = 0.02
    STALL_STEPS = 5  # control steps over which a palm that moved less than STALL_MOVE (m) has stalled
    STALL_MOVE = 0.002

    def __init__(
        self, env: HandoverEnv, timing: ReleaseTiming | None = None, offer: PalmOffer | None = None
    ) -> None:
        self.tracker = PalmTracker(offer)
        super().__init__(env, timing)

    def _draw(self) -> None:
        self._wait_extra = int(self.rng.integers(0, 8))
        self._lying_rotation: mink.SO3 | None = None  # set when the approach starts
        self._palm_track: dict[str, list[np.ndarray]] = {}  # measured palm positions per phase, robot frame
        self._rise_level: dict[str, float] = {}  # the height a phase's level leg holds, robot frame, m
        self._depth: float | None = None  # how far the held object hangs below its origin, m (act)
        self.tracker.reset()

    # ------------------------------------------------------------------------------------ geometry
    def toward_robot(self) -> np.ndarray:
        """Unit vector along the corridor from the zone toward the robot, robot frame."""
        return corridor_toward_robot(self.env)

    def surgeon_palm(self, live: bool) -> np.ndarray:
        """The surgeon's right palm surface centre, robot frame: live (its last reading) or expected
        (where it was last offered, else the zone's centre, where it will be when receiving)."""
        t = self.tracker
        if live and t.position is not None:
            world = t.position
        elif t.last_offered is not None:
            world = t.last_offered
        else:
            world = np.asarray(self.env.zone.center, dtype=float)
        return self.to_robot(world)

    def standoff_palm(self) -> np.ndarray:
        """The palm the standoff is measured from (robot frame): the live one while offered."""
        return self.surgeon_palm(live=self.tracker.offered)

    def read_palm(self) -> None:
        """One perception reading of the surgeon's right palm (the live site pose, privileged)."""
        read_surgeon_palm(self.env, "right", self.tracker)

    def receiving_point(self) -> np.ndarray:
        """Where on the surgeon's live palm the object goes (its surface, robot frame, m)."""
        short = self.GRASP_SHORT if self.grasped else 0.0
        return self.surgeon_palm(live=True) + self.toward_robot() * short

    @property
    def laid(self) -> bool:
        """This episode lays the object on the surgeon's palm on its edge and then flat (module doc)."""
        return not self.grasped and self.env.held in LAID_CLASSES

    def _tip_sign(self) -> float:
        """+1 where the tip rolls the palm toward robot-frame +y (the right hand's midline), else -1."""
        return 1.0 if self.side == "right" else -1.0

    @property
    def lying(self) -> bool:
        """This episode hands the object lying across the surgeon's palm."""
        return self.grasped and self.env.held in LYING_CLASSES

    def lying_rotation(self, info: dict[str, Any]) -> mink.SO3:
        """The held object's orientation for a lying handover (robot frame): its axis (local z) along
        the surgeon's palm width (horizontal, across the corridor), turned the shortest way from now,
        to the side that puts the robot's palm over it facing down."""
        now = self.object_pose(info).rotation()
        axis = now.as_matrix()[:, 2]
        across = np.cross(np.array([0.0, 0.0, 1.0]), self.toward_robot())
        best: tuple[float, mink.SO3] | None = None
        for target in (across, -across):
            turn_axis = np.cross(axis, target)
            angle = math.atan2(float(np.linalg.norm(turn_axis)), float(axis @ target))
            turn = mink.SO3.exp(turn_axis / max(float(np.linalg.norm(turn_axis)), 1e-9) * angle)
            facing_up = float(turn.apply(self.palm_normal())[2])
            if best is None or facing_up < best[0]:
                best = (facing_up, turn @ now)
        assert best is not None
        return best[1]

    def _lying_pose(self, info: dict[str, Any], palm: np.ndarray, height: float) -> mink.SE3:
        """The object lying ``height`` (m) above the cradle of the surgeon's palm point ``palm``."""
        cls = self.env.scene.objects[self.env.held]
        radius = float(cls.cls.parts[0].size[0])
        rotation = self._lying_rotation
        assert rotation is not None
        # Centre the mass (not the origin) over the palm's width: a bottle's neck shifts it.
        com = rotation.apply(self.env.model.body_ipos[self.env.object_ids(self.env.held)[0]])
        point = palm + np.array([0.0, 0.0, radius + height]) + self.toward_robot() * self.CRADLE_SHIFT
        return mink.SE3.from_rotation_and_translation(rotation, point - com + self._noise)

    def _object_point(self, palm: np.ndarray, height: float, throw: float | None = None) -> np.ndarray:
        """The object's origin ``height`` (m, its underside) above ``palm`` (robot frame); an object on
        the open palm aimed ``throw`` (m, default :attr:`PALM_THROW`) against the tip."""
        rest = self.env.scene.objects[self.env.held].cls.rest_height if self._depth is None else self._depth
        point = palm + np.array([0.0, 0.0, rest + height]) + self._noise
        if not self.grasped:
            point[1] -= self._tip_sign() * (self.PALM_THROW if throw is None else throw)
        return point

    def _release_point(self, height: float) -> np.ndarray:
        """The object's origin ``height`` (m, its underside) above the live receiving point, aimed as
        released: a :attr:`laid` object :attr:`LAID_THROW` against the tip."""
        throw = self.LAID_THROW if self.laid else None
        return self._object_point(self.receiving_point(), height, throw)

    def surgeon_touches(self) -> bool:
        """The surgeon's hand touches the held object (privileged contact state)."""
        _, geoms = self.env.object_ids(self.env.held)
        return self.env.surgeon.hand_contact(self.env.data, geoms)

    # ------------------------------------------------------------------------------------ control
    @property
    def holding_back(self) -> bool:
        """Until the palm has first been offered, the approach keeps the arm where it is: moving toward
        a hand that is still being held out brings the robot inside its protective separation."""
        return self.phase == "approach" and self.tracker.last_offered is None

    def _set_goal(self, info: dict[str, Any]) -> None:
        if self.holding_back:
            return
        if self.lying and self.phase in self.TRACKING:
            self._set_lying_goal(info)
        elif self.phase in ("approach", "wait"):
            wait = self.standoff_palm() + self.toward_robot() * self.WAIT_DISTANCE
            self.move_object_to(info, self._rise_first(info, self._object_point(wait, self.WAIT_CLEARANCE)))
        elif self.phase == "over":
            self.move_object_to(info, self._release_point(self.OVER_CLEARANCE))
        elif self.phase == "present":
            self.move_object_to(info, self.present_point(info))
        elif self.phase == "release":
            self.begin_release()
        elif self.phase == "lay":  # sideways only: the palm's face leaves the object's lean at once
            out = np.array([0.0, -self._tip_sign() * self.LAY_OUT, 0.0])
            self._aim_palm(self.palm().translation() + out, self.palm().rotation())
        elif self.phase == "retract":
            away = self.retract_shift(info)
            if self.lying:  # the palm is over the object: straight up off it
                away = -self.palm_normal() * self.timing.retract + np.array([0.0, 0.0, self.timing.lift])
            shift = away + self.toward_robot() * self.BACK_OUT
            if self.grasped:
                self.move_palm_by(shift)
            else:  # the tipped palm backs off as it is: rolling back to palm-up on the way (at the slow
                # tip speed, long after the translation) swept the little finger down onto the object
                self._aim_palm(self.palm().translation() + shift, self.palm().rotation())

    def _rise_first(self, info: dict[str, Any], goal: np.ndarray) -> np.ndarray:
        """``goal`` (robot frame, m), or, while the object is more than :attr:`RISE_BELOW` below it and
        more than :attr:`RISE_ALIGN` off it horizontally, the point of ``goal``'s vertical at the
        object's height when this phase first aimed there (see the constants)."""
        now = self.object_pose(info).translation()
        # The level leg holds the height the phase started at: re-aimed at the object's height of the
        # moment, the arm sagging under the reach lowered the goal step by step (a grasped gauze, from
        # the carry pose: 10 cm down in 1.5 s, and the approach timed out 12 cm under its standoff).
        level = self._rise_level.setdefault(self.phase, float(now[2]))
        return rise_first(now, goal, self.RISE_BELOW, self.RISE_ALIGN, level)

    def _set_lying_goal(self, info: dict[str, Any]) -> None:
        if self._lying_rotation is None:
            self._lying_rotation = self.lying_rotation(info)
        if self.phase in ("approach", "wait"):
            wait = self.standoff_palm() + self.toward_robot() * self.WAIT_DISTANCE
            self.move_object_pose_to(info, self._lying_pose(info, wait, self.WAIT_CLEARANCE))
        else:
            height = self.OVER_CLEARANCE if self.phase == "over" else self.LYING_PRESENT_HEIGHT
            self.move_object_pose_to(info, self._lying_pose(info, self.surgeon_palm(live=True), height))

    def _stalled(self) -> bool:
        """The palm has stopped short of its goal: the commanded pose is there, and the measured palm
        moved less than :attr:`STALL_MOVE` over the last :attr:`STALL_STEPS` steps of this phase."""
        if self.side not in self.arm.goals:
            return False
        track = self._palm_track.setdefault(self.phase, [])
        track.append(self.palm().translation())
        del track[: -self.STALL_STEPS]
        moved = float(np.linalg.norm(track[-1] - track[0]))
        full = len(track) == self.STALL_STEPS
        return full and self.arm.at_goal(self.side, 1e-3) and moved < self.STALL_MOVE

    def _phase_finished(self, info: dict[str, Any], reached: bool) -> bool:
        n = self.steps_in_phase
        if not self.grasped and self.phase in ("over", "present") and self._stalled():
            return True  # the palm-up arm is at its reach: waiting longer only costs episode time
        if self.phase == "lay" and n >= self.LAY_STEPS:
            return True
        if self.holding_back:
            return False
        if self.phase == "approach" and not reached:
            return n >= self.APPROACH_STEPS
        if self.phase == "wait":
            return self.tracker.offered and n >= self._dwell + self._wait_extra
        if self.phase == "present" and self.grasped and self.surgeon_touches():
            return n >= 2  # the surgeon holds it: let go
        return super()._phase_finished(info, reached)

    # ------------------------------------------------------------------------------------ closed loop
    def present_point(self, info: dict[str, Any]) -> np.ndarray:
        """Where the object's origin goes in ``present`` (robot frame, m), over the live palm."""
        if self.lying:
            palm = self.surgeon_palm(live=True)
            return self._lying_pose(info, palm, self.LYING_PRESENT_HEIGHT).translation()
        height = self.PRESENT_HEIGHT["grasp" if self.grasped else "palm"]
        return self._release_point(height)

    def off_palm(self, info: dict[str, Any]) -> bool:
        """The object is more than :attr:`REAPPROACH_OFFSET` (horizontally) off its present point."""
        gap = self.object_pose(info).translation() - self.present_point(info)
        return float(np.linalg.norm(gap[:2])) > self.REAPPROACH_OFFSET

    def advance(self) -> None:
        """The next phase; ``lay`` only for a :attr:`laid` object."""
        super().advance()
        if self.phase == "lay" and not self.laid:
            super().advance()

    def _enter(self, phase: str) -> None:
        """Go (back) to ``phase``: its goal is set afresh, its step count starts again."""
        self.phase, self.steps_in_phase, self._goal_set = phase, 0, False
        self._palm_track.pop(phase, None)
        self._rise_level.pop(phase, None)

    def _go_back(self, info: dict[str, Any]) -> None:
        """The backward transitions of the module docstring, from this step's palm reading."""
        if self.phase in ("over", "present") and self.tracker.withdrawn:
            self._enter("wait")
        elif self.phase == "present" and self.off_palm(info):
            self._enter("over")
        elif (
            self.phase == self.release_phase and self.grasped and self._opening < 0.5 and self.off_palm(info)
        ):
            self._opening = 0.0  # still held: close again and come down anew
            self._enter("over")

    def _read_depth(self, info: dict[str, Any]) -> None:
        """The underside the clearances are measured from: a grasped object's lowest point as it hangs
        in the hand now (the deployment's raked gauze is carried on its edge, 5 cm below its origin:
        aimed with its lying rest height, its lower edge struck the surgeon's curled fingertips and
        shoved the base back out of reach, deployment seed 3), else its rest height on the palm."""
        cls = self.env.scene.objects[self.env.held].cls
        rotation = self.object_pose(info).rotation().as_matrix()
        self._depth = depth_below_origin(cls, rotation) if self.grasped else cls.rest_height

    def act(self, obs: dict[str, Any], info: dict[str, Any]) -> np.ndarray:
        self.read_palm()
        self._read_depth(info)
        if not self.done:
            self._go_back(info)
        if self.holding_back:
            self.steps_in_phase = 0  # the approach's time limit runs from when it starts to move
        if self.phase in self.TRACKING:
            self._goal_set = False  # re-aim at the live palm this step
        if self.phase == self.release_phase and not self.tracker.offered and self._last_arm is not None:
            return self._hold()
        return super().act(obs, info)

    def _hold(self) -> np.ndarray:
        """The last arm targets and the hand's opening as they are: the release waits for the palm."""
        assert self._last_arm is not None
        return np.concatenate([self._last_arm, self.hand_targets()]).astype(np.float32)
