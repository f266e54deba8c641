"""A slew limit on the arm joint targets a policy sends to the walking G1 (LeRobot's robots have the
same guard as ``max_relative_target``).

A palm-site IK at a joint limit can jump to another solution branch between two control periods
(measured in the deployment: with the wrist roll pinned at its -1.97 rad limit during a handover, the
shoulder yaw target swung 2.7 rad in 0.2 s, the arm flailed at 17 rad/s and L3 latched on e^O). The
per-skill experts were made on fixed-base tasks without L3, where such a jump is a glitch, not a
stop. Each arm joint target may move at most ``max_speed`` rad/s from the last one sent; the normal
motions of the experts (palm 0.3 m/s, 1.5 rad/s) stay well inside it, and the hand servo targets and
the base command are left alone.
"""

from __future__ import annotations

import numpy as np

MAX_ARM_TARGET_SPEED = 3.0  # rad/s per joint


class JointSlewLimit:
    """Clips the arm entries (``arm_index``, into the workflow env's action) of successive actions.

    Args:
        arm_index: positions of the arm joint targets in the action vector.
        dt: the control period, s.
        max_speed: rad/s per joint.
    """

    def __init__(self, arm_index: np.ndarray, dt: float, max_speed: float = MAX_ARM_TARGET_SPEED) -> None:
        if not max_speed > 0.0 or not dt > 0.0:
            raise ValueError(f"joint slew limit: max_speed={max_speed}, dt={dt}: both must be > 0")
        self.arm_index = np.asarray(arm_index, dtype=int)
        self.step = max_speed * dt
        self.last: np.ndarray | None = None

    def start(self, action: np.ndarray) -> None:
        """The targets in force now (the first limited action moves from these)."""
        self.last = np.asarray(action, dtype=np.float64)[self.arm_index].copy()

    def __call__(self, action: np.ndarray) -> np.ndarray:
        out = np.array(action, dtype=np.float64, copy=True)
        arm = out[self.arm_index]
        if self.last is not None:
            arm = self.last + np.clip(arm - self.last, -self.step, self.step)
            out[self.arm_index] = arm
        self.last = arm.copy()
        return out
