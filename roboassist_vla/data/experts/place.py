"""The place expert for :class:`~roboassist_vla.envs.tasks.PlaceEnv`: put the held object down inside
the handover table's target area and let go.

Phases (on :class:`~roboassist_vla.data.experts.held_object.HeldObjectExpert`):

1. ``carry``: the object over its release point in the target area, :attr:`PlaceExpert.CARRY_CLEARANCE`
   above the table top.
2. ``lower``: down until its underside is :attr:`PlaceExpert.DROP` above the top.
3. ``release``: a closed grasp opens over a few steps; an object on the open palm is tipped off (the
   palm rolls over toward the midline); then a short wait.
4. ``retract``: the open hand backs off along the grasp's pre-grasp line and up (a tipped palm: up);
   then ``done``.

The release point is the target area's centre moved by :data:`RELEASE_OFFSET` (per start kind) plus
seeded noise. Lengths in metres.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np

from roboassist_vla.data.experts.held_object import HeldObjectExpert
from roboassist_vla.sim.scene.tables import HANDOVER_TABLE

# Where the object's origin is let go relative to the target area's centre, robot frame (x forward,
# y left), m, for the right hand, by start kind: a grasp puts it down a little short of the centre
# (reach); a tipped palm throws it a few cm toward the midline (+y), so it starts on the far side.
RELEASE_OFFSET = {"grasp": (-0.03, -0.02), "palm": (-0.06, -0.05)}


class PlaceExpert(HeldObjectExpert):
    """Scripted place of ``env.held`` in a :class:`PlaceEnv`: ``Expert(env)``, ``reset(seed)``,
    ``act(obs, info)``, ``done``."""

    phases = ("carry", "lower", "release", "retract")
    CARRY_CLEARANCE = 0.07  # m between the object's underside and the table top while carrying
    # m (min, max, seeded) between the object's underside and the top where the hand lets go, by start:
    # a grasp sets it down; the palm under a lying object needs room to tip over without hitting the top.
    DROP: ClassVar[dict[str, tuple[float, float]]] = {"grasp": (0.003, 0.008), "palm": (0.05, 0.06)}

    def _draw(self) -> None:
        self._drop_u = float(self.rng.uniform())

    def table_top(self) -> float:
        """Height of the handover table's top surface in the robot frame, m."""
        m, d = self.env.model, self.env.data
        top = m.geom(self.env.scene.tables[HANDOVER_TABLE].top_geom).id
        return float(self.to_robot(d.geom_xpos[top] + np.array([0.0, 0.0, m.geom_size[top][2]]))[2])

    def release_point(self, height: float) -> np.ndarray:
        """The object's release target (robot frame, m), its underside ``height`` above the top."""
        dx, dy = RELEASE_OFFSET["grasp" if self.grasped else "palm"]
        center = self.to_robot(np.r_[self.env.target_area().center[:2], 0.0])
        y = center[1] + (dy if self.side == "right" else -dy)
        rest = self.env.scene.objects[self.env.held].cls.rest_height
        return np.array([center[0] + dx, y, self.table_top() + rest + height]) + self._noise

    def _set_goal(self, info: dict[str, Any]) -> None:
        if self.phase == "carry":
            self.move_object_to(info, self.release_point(self.CARRY_CLEARANCE))
        elif self.phase == "lower":
            low, high = self.DROP["grasp" if self.grasped else "palm"]
            self.move_object_to(info, self.release_point(low + (high - low) * self._drop_u))
        elif self.phase == "release":
            self.begin_release()
        elif self.phase == "retract":
            self.move_palm_by(self.retract_shift(info))
