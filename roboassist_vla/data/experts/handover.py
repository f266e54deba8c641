"""The handover expert for :class:`~roboassist_vla.envs.tasks.HandoverEnv`: deliver the held object into
the surgeon's extended hand, entering Ω_op only through the handover corridor.

Phases (on :class:`~roboassist_vla.data.experts.held_object.HeldObjectExpert`):

1. ``approach``: the object to a waiting point on the corridor's axis, :attr:`HandoverExpert.WAIT_DISTANCE`
   short of the handover zone's centre (the receiving palm) on the robot's side, above palm height.
2. ``wait``: until the surgeon holds the hand out (surgeon phase ``"receiving"``), plus a seeded dwell.
3. ``over``: along the corridor to above the surgeon's palm, at the waiting height (clear of the
   curled fingertips at the palm's end: a horizontal sweep into the hand knocks an upright object over).
4. ``present``: straight down into the hand: a grasped object onto the surgeon's palm (the phase ends
   as soon as the surgeon's hand touches it, "the surgeon holds it"); an object lying on the robot's
   open palm to just above the surgeon's palm.
5. ``release``: the grasp opens, or the palm tips the object onto the surgeon's palm.
6. ``retract``: the hand backs off the object, up and back out along the corridor; then ``done``.

Targets come from privileged state: the zone (``env.zone``), the surgeon's live palm site and the
object's pose. Lengths in metres.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import numpy as np

from roboassist_vla.data.experts.held_object import HeldObjectExpert


class HandoverExpert(HeldObjectExpert):
    """Scripted handover of ``env.held`` in a :class:`HandoverEnv`: ``Expert(env)``, ``reset(seed)``,
    ``act(obs, info)``, ``done``."""

    phases = ("approach", "wait", "over", "present", "release", "retract")
    WAIT_DISTANCE = 0.12  # m short of the zone centre along the corridor while waiting
    WAIT_CLEARANCE = 0.1  # m above the surgeon's palm surface (object underside) while waiting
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
    BACK_OUT = 0.1  # m back along the corridor while retracting

    def _draw(self) -> None:
        self._wait_extra = int(self.rng.integers(0, 8))

    # ------------------------------------------------------------------------------------ geometry
    def toward_robot(self) -> np.ndarray:
        """Unit vector along the corridor from the zone toward the robot, robot frame."""
        yaw = self.env.zone.yaw
        world = np.array([math.cos(yaw), math.sin(yaw), 0.0])
        rot = self.to_robot(world) - self.to_robot(np.zeros(3))
        return rot / np.linalg.norm(rot)

    def surgeon_palm(self, live: bool) -> np.ndarray:
        """The surgeon's right palm surface centre, robot frame: live (privileged) or the zone's centre
        (where it will be when receiving)."""
        env = self.env
        world = env.data.site(env.scene.surgeon.palm_sites["right"]).xpos if live else env.zone.center
        return self.to_robot(np.asarray(world, dtype=float))

    def receiving_point(self) -> np.ndarray:
        """Where on the surgeon's live palm the object goes (its surface, robot frame, m)."""
        short = self.GRASP_SHORT if self.grasped else 0.0
        return self.surgeon_palm(live=True) + self.toward_robot() * short

    def _object_point(self, palm: np.ndarray, height: float) -> np.ndarray:
        rest = self.env.scene.objects[self.env.held].cls.rest_height
        point = palm + np.array([0.0, 0.0, rest + height]) + self._noise
        if not self.grasped:
            point[1] -= self.PALM_THROW if self.side == "right" else -self.PALM_THROW
        return point

    def surgeon_touches(self) -> bool:
        """The surgeon's hand touches the held object (privileged contact state)."""
        _, geoms = self.env.object_ids(self.env.held)
        return self.env.surgeon.hand_contact(self.env.data, geoms)

    # ------------------------------------------------------------------------------------ control
    def _set_goal(self, info: dict[str, Any]) -> None:
        if self.phase == "approach":
            wait = self.surgeon_palm(live=False) + self.toward_robot() * self.WAIT_DISTANCE
            self.move_object_to(info, self._object_point(wait, self.WAIT_CLEARANCE))
        elif self.phase == "over":
            self.move_object_to(info, self._object_point(self.receiving_point(), self.OVER_CLEARANCE))
        elif self.phase == "present":
            height = self.PRESENT_HEIGHT["grasp" if self.grasped else "palm"]
            self.move_object_to(info, self._object_point(self.receiving_point(), height))
        elif self.phase == "release":
            self.begin_release()
        elif self.phase == "retract":
            self.move_palm_by(self.retract_shift(info) + self.toward_robot() * self.BACK_OUT)

    def _phase_finished(self, info: dict[str, Any], reached: bool) -> bool:
        n = self.steps_in_phase
        if self.phase == "wait":
            return info.get("surgeon_phase") == "receiving" and n >= self._dwell + self._wait_extra
        if self.phase == "present" and self.grasped and self.surgeon_touches():
            return n >= 2  # the surgeon holds it: let go
        return super()._phase_finished(info, reached)
