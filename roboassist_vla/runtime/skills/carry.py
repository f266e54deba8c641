"""The carry posture: what a one-hand grasp skill does after its lift, before the base may move.

A grasp expert ends holding the object where it lifted it: at the edge of the right arm's reach
(0.3-0.45 m ahead of the pelvis), held by the fingers' squeeze alone. Walked like that, the first
turn of the base swings the object's inertia against that squeeze and the palm slides off it. The
carry posture, before the skill reports success:

- ``stow``: the palm moves, its orientation unchanged (the object stays level as it was lifted), to
  :data:`CARRY_AHEAD` in the robot frame: in close to the torso, inside the envelope in which the
  locomotion policy walks without stepping to rebalance (palms <= 0.30 m ahead, 0-0.2 m above the
  pelvis), at :data:`STOW_SPEED`, with the base still;
- ``firm`` (the side wrap of an upright bottle or cup, held by the fingers' friction alone): the
  fingers that closed on it are driven :data:`FIRM_FRACTION` of their range further closed (the
  thumb's swing, which sets the grasp type, is kept): the position servos then press with more of
  their torque (at most their ``forcerange``, the real hand's limit). The pinches from above (claw,
  lateral, the gauze's edge pinch) keep their shape: closing them further moves the fingertips off
  the object (measured: a firmed edge pinch threw the gauze at the base's first step, 0.6 s into the
  walk; unfirmed it stayed in the hand).

The executor then holds these joint targets while the base walks (the hand keeps its pose in the
robot frame), and navigation limits the base's speed and acceleration while something is held
(:data:`~roboassist_vla.runtime.base_motion.CARRYING`). Frames: the robot frame
(:mod:`~roboassist_vla.control.robot_frame`), m.
"""

from __future__ import annotations

from typing import Any

import mink
import numpy as np

from roboassist_vla.control import ArmIK, ArmIKConfig, PalmTarget
from roboassist_vla.grasping.styles import GRASP_STYLES
from roboassist_vla.runtime.expert_view import ExpertView

# The carried palm site, robot frame, m: at most 0.24 m ahead (the policy's envelope is 0.30 m);
# sideways inside CARRY_Y_RANGE (clear of the torso); at the height the lift left it: lowered, the
# object would be dragged back over the table's edge, and closer in at 0.2 m height the right arm
# does not reach (measured: the palm stopped 3-5 cm low).
CARRY_AHEAD = 0.2
CARRY_Y_RANGE = (-0.26, -0.14)
STOW_SPEED = 0.15  # m/s of the commanded palm: slow, the object's inertia stays far below the squeeze
FIRM_FRACTION = 0.3
STOW_TOLERANCE = 0.01  # m between the palm site and its goal at which the stow has arrived


class CarryStow:
    """Moves the held object of a one-hand grasp into the carry posture (see the module docstring).

    Args:
        view: the grasp skill's view of the workflow env (its right arm and hand).
        last_action: the grasp policy's last action in the view's layout (7 arm joints, 6 hand servos).
    """

    def __init__(self, view: ExpertView, last_action: np.ndarray) -> None:
        self.view = view
        self.side = view.layout.primary_side
        self.ik = ArmIK(view.model, view.scene.robot, ArmIKConfig(max_iterations=20, position_tolerance=0.02),
                        mocap_source=view.data)  # fmt: skip
        self._joints = view.layout.arm_joints()
        self._qadr = np.array([view.model.joint(j).qposadr[0] for j in self._joints])
        last = np.asarray(last_action, dtype=float)
        self._arm = last[view.layout.action_index(self._joints)]
        ranges = np.array([view.model.actuator(a).ctrlrange for a in view.layout.hand_actuators()])
        hand = last[view.layout.action_index(view.layout.hand_actuators())]
        style = GRASP_STYLES.get(view.target)
        self.hand = firm_hand(ranges, hand) if style is not None and style.palm == "side" else hand
        palm = self.ik.palm_pose(self._commanded_qpos(), self.side)
        x, y, z = palm.translation()
        self.waypoints = [np.array([min(x, CARRY_AHEAD), np.clip(y, *CARRY_Y_RANGE), z])]
        self.goal = self.waypoints[-1]
        self._rotation = palm.rotation()
        self._commanded = palm.translation()
        self._step = STOW_SPEED * view.control_dt

    def _commanded_qpos(self) -> np.ndarray:
        """The state with the arm at its last commanded joints (the IK steps from its own solution)."""
        qpos = self.view.data.qpos.copy()
        qpos[self._qadr] = self._arm
        return qpos

    def act(self, obs: dict[str, Any], info: dict[str, Any]) -> np.ndarray:
        """This control period's action (the view's layout: 7 arm joint targets, 6 hand targets). The
        palm goal is in the robot frame: a walking base that shifts its weight carries it along."""
        if len(self.waypoints) > 1 and float(np.linalg.norm(self.waypoints[0] - self._commanded)) < 1e-6:
            self.waypoints.pop(0)
        gap = self.waypoints[0] - self._commanded
        length = max(float(np.linalg.norm(gap)), 1e-12)
        self._commanded = self._commanded + gap * min(1.0, self._step / length)
        target = PalmTarget(self.side, tuple(self._commanded.tolist()), tuple(self._rotation.wxyz.tolist()))
        result = self.ik.solve(self._commanded_qpos(), [target])
        if result.joint_targets:
            self._arm = np.array([result.joint_targets[j] for j in self._joints])
        return np.concatenate([self._arm, self.hand])

    @property
    def arrived(self) -> bool:
        """The commanded palm is at the goal and the measured palm site within :data:`STOW_TOLERANCE`."""
        if float(np.linalg.norm(self.goal - self._commanded)) > 1e-6:
            return False
        return float(np.linalg.norm(self.palm_in_robot().translation() - self.goal)) < STOW_TOLERANCE

    def palm_in_robot(self) -> mink.SE3:
        """The measured palm site pose, robot frame."""
        return self.ik.palm_pose(self.view.data.qpos, self.side)


def firm_hand(ranges: np.ndarray, targets: np.ndarray) -> np.ndarray:
    """The hand servo targets ``targets`` (rad, actuator order; ``ranges`` (6, 2) their control ranges)
    with every closed servo but the thumb's swing (actuator 0) :data:`FIRM_FRACTION` of its range
    further closed, clipped to the range."""
    lo, hi = np.asarray(ranges, dtype=float).T
    fractions = (np.asarray(targets, dtype=float) - lo) / (hi - lo)
    closing = fractions > 0.05
    closing[0] = False
    fractions = np.where(closing, np.minimum(1.0, fractions + FIRM_FRACTION), fractions)
    return lo + fractions * (hi - lo)
