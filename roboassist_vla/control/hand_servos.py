"""The hands' position servos as named targets: the one place hand commands become ``data.ctrl``.

Both body controllers (:class:`~roboassist_vla.control.WholeBodyController` for the walking G1,
:class:`~roboassist_vla.control.FixedBaseController` for the per-skill task scenes) write the
hands through this, so hand commands mean the same thing whatever holds the base. ``data.ctrl`` is
the memory: a servo not named in a command keeps its last target.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import mujoco
import numpy as np

from roboassist_vla.control.exceptions import ControlConfigError


class HandServos:
    """The hand actuators named ``actuators`` (position servos, targets in rad)."""

    def __init__(self, model: mujoco.MjModel, actuators: Sequence[str]) -> None:
        self.id_of = {name: model.actuator(name).id for name in actuators}
        self.ids = np.array(list(self.id_of.values()), dtype=int)

    def apply(self, data: mujoco.MjData, targets: Mapping[str, float]) -> None:
        """Write the named servos' targets into ``data.ctrl``.

        Raises:
            ControlConfigError: a name is not a hand actuator of the robot.
        """
        for name, target in targets.items():
            actuator = self.id_of.get(name)
            if actuator is None:
                raise ControlConfigError("hand_targets", name, "a hand actuator of the robot")
            data.ctrl[actuator] = target

    def open(self, data: mujoco.MjData) -> None:
        """All targets to 0 (open)."""
        data.ctrl[self.ids] = 0.0
