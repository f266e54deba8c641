"""The machinery the scripted arm experts share: :class:`~roboassist_vla.data.experts.grasp.GraspExpert`
(and its edge-grasp subclass) and the two-hand grasp and place experts.

- a seeded speed for the rate-limited :class:`~roboassist_vla.control.CartesianArmController`;
- seeded phase durations (dwell at a reached goal, closing, settling), in control steps;
- the IK stepped from the arms' last commanded joints, not the measured ones;
- the phase advance: a ``close`` phase lasts its closing plus settling steps; any other phase ends once
  its goal is reached (:meth:`ArmScriptExpert._reached`) and the dwell is over, or at the timeout.
"""

from __future__ import annotations

from abc import abstractmethod
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from roboassist_vla.control import CartesianArmConfig, CartesianArmController
from roboassist_vla.data.experts.base import ScriptedExpert

if TYPE_CHECKING:
    from roboassist_vla.control import ArmIK
    from roboassist_vla.envs.base import RoboAssistEnv


@dataclass
class GraspTiming:
    """Speeds and durations; each episode scales them by a seeded factor (``variation``)."""

    speed: float = 0.3  # m/s of the commanded palm
    angular_speed: float = 1.5  # rad/s
    reach_height: float = 0.08  # the reach waypoint is this far above the pre-grasp point, m
    dwell: tuple[int, int] = (2, 6)  # steps to wait at a reached goal (min, max)
    close_steps: tuple[int, int] = (12, 20)
    settle_steps: tuple[int, int] = (6, 10)
    max_phase_steps: int = 60
    settle_error: float = 0.006  # a goal counts as reached when the palm site is this close to it, m
    variation: float = 0.2  # speeds are scaled by a factor in [1 - v, 1 + v]


class ArmScriptExpert(ScriptedExpert):
    """Base of the scripted arm experts. A subclass sets ``env``, ``timing``, ``ik``, ``arm`` and
    ``_arm_qpos`` (the ``qpos`` addresses of the joints its action drives, in action order) before
    ``super().__init__()``, and calls :meth:`_draw_speed` then :meth:`_draw_script` in its ``_on_reset``
    (any draws of its own in between keep their place in the seeded stream)."""

    env: RoboAssistEnv
    timing: GraspTiming
    ik: ArmIK
    arm: CartesianArmController
    _arm_qpos: np.ndarray

    def _draw_speed(self) -> float:
        """Draw the episode's speed factor and rebuild the arm controller with it; returns the factor."""
        t = self.timing
        scale = 1.0 + self.rng.uniform(-t.variation, t.variation)
        self.arm = CartesianArmController(
            self.ik,
            CartesianArmConfig(max_speed=t.speed * scale, max_angular_speed=t.angular_speed * scale,
                               dt=self.env.control_dt),
        )  # fmt: skip
        return scale

    def _draw_script(self) -> None:
        """Draw the episode's phase durations (steps) and clear the script's per-episode state."""
        t, rng = self.timing, self.rng
        self._dwell = int(rng.integers(t.dwell[0], t.dwell[1] + 1))
        self._close_steps = int(rng.integers(t.close_steps[0], t.close_steps[1] + 1))
        self._settle_steps = int(rng.integers(t.settle_steps[0], t.settle_steps[1] + 1))
        self._closure = 0.0
        self._goal_set = False
        self._last_arm: np.ndarray | None = None

    def _commanded_qpos(self) -> np.ndarray:
        """The state with the arms where they were last commanded: the IK then steps from its own last
        solution. Solving from the measured, lagging arm instead feeds the joint PD's tracking error
        back into the targets, and the arm chatters (measured: elbow at ~4 rad/s while the palm goal
        stood still, the palm 3 cm off its goal)."""
        qpos = self.env.data.qpos.copy()
        if self._last_arm is not None:
            qpos[self._arm_qpos] = self._last_arm
        return qpos

    @abstractmethod
    def _reached(self) -> bool:
        """Whether the current phase's goal counts as reached (called once per step of a moving phase)."""

    def _maybe_advance(self) -> None:
        n = self.steps_in_phase
        if self.phase == "hold":
            return
        if self.phase == "close":
            if n >= self._close_steps + self._settle_steps:
                self.advance()
                self._goal_set = False
            return
        if (self._reached() and n >= self._dwell) or n >= self.timing.max_phase_steps:
            self.advance()
            self._goal_set = False
