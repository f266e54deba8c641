"""End-effector commands to joint targets: the teleop processor of the simulated G1.

Each call integrates an :class:`~roboassist_vla.teleoperators.ee_command.EECommand` over one control
period into a palm **goal** held in the robot (pelvis) frame, solves the palm IK
(:class:`~roboassist_vla.control.ArmIK`, mink) for it from the measured state, and returns the
action of our layout (:mod:`roboassist_vla.envs.layout`): arm joint targets (rad) and hand servo
targets (rad), plus the base velocity for a moving-base task. What a dataset records is therefore the
same joint-target action a scripted expert produces.

The goal advances only while it stays reachable (IK residual within tolerance) and within
``max_lead`` of the measured palm: at a joint limit or against a table the goal stops instead of
running away, so reversing the command moves the hand at once.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import mink
import numpy as np

from roboassist_vla.control import ArmIK, ArmIKConfig, HandController, PalmTarget

if TYPE_CHECKING:
    from roboassist_vla.control.hand_control import HandPreset
    from roboassist_vla.envs.base import RoboAssistEnv
    from roboassist_vla.teleoperators.ee_command import EECommand

ARM_DOF = 7
HAND_DOF = 6
SIDE_DOF = ARM_DOF + HAND_DOF


class EEVelocityControl:
    """Turns end-effector commands into the env's action vector for its primary arm and hand.

    Args:
        env: the environment (its model for the IK, its data for the measured state).
        max_linear_speed, max_angular_speed: commands are clipped to these norms, m/s and rad/s.
        max_lead: how far the goal may lead the measured palm, m.
        hand_preset: the hand shape of ``hand.closure = 1`` (a preset name or a :class:`HandPreset`).
    """

    def __init__(
        self,
        env: RoboAssistEnv,
        max_linear_speed: float,
        max_angular_speed: float,
        max_lead: float,
        hand_preset: str | HandPreset,
    ) -> None:
        self.env = env
        self.side = env.layout.primary_side
        self.max_linear_speed = max_linear_speed
        self.max_angular_speed = max_angular_speed
        self.max_lead = max_lead
        self.hand_preset = hand_preset
        self.ik = ArmIK(
            env.model, env.scene.robot, ArmIKConfig(max_iterations=15, position_tolerance=0.02),
            mocap_source=env.data,
        )  # fmt: skip
        self.hands = HandController(env.model, env.scene.robot)
        self._arm_joints = [j for j in env.layout.arm_joints() if j.startswith(self.side)]
        model = env.model
        self._arm_qpos = np.array([model.jnt_qposadr[model.joint(j).id] for j in self._arm_joints])
        self._chunk = SIDE_DOF * env.layout.sides.index(self.side)
        self.goal: mink.SE3 | None = None
        self.action: np.ndarray | None = None

    def reset(self, action: np.ndarray) -> None:
        """Continue from ``action`` (e.g. the one holding the current pose, or the joint targets a
        replay or policy just sent): the goal becomes the palm pose of its arm joint targets."""
        self.action = np.asarray(action, dtype=np.float32).copy()
        self.goal = self.ik.palm_pose(self._commanded_qpos(self.action), self.side)

    def palm_position(self) -> np.ndarray:
        """The measured palm site position in the robot frame, m."""
        return self.ik.palm_pose(self.env.data.qpos, self.side).translation()

    def __call__(self, command: EECommand) -> np.ndarray:
        """The action vector for ``command`` over one control period (see the module docstring)."""
        if self.goal is None or self.action is None:
            raise RuntimeError("EEVelocityControl.reset() must run before the first command")
        dt = self.env.control_dt
        v = _clip_norm(np.asarray(command.linear, dtype=float), self.max_linear_speed)
        w = _clip_norm(np.asarray(command.angular, dtype=float), self.max_angular_speed)
        action = self.action.copy()
        if np.any(v) or np.any(w):
            self._advance(v * dt, w * dt, action)
        hand = self.hands.targets(self.side, self.hand_preset, blend=float(command.hand_closure))
        action[self._chunk + ARM_DOF : self._chunk + SIDE_DOF] = list(hand.values())
        if self.env.layout.base:
            action[-3:] = command.base
        self.action = action
        return action.copy()

    def _advance(self, dpos: np.ndarray, drot: np.ndarray, action: np.ndarray) -> None:
        assert self.goal is not None
        candidate = mink.SE3.from_rotation_and_translation(
            mink.SO3.exp(drot) @ self.goal.rotation(), self.goal.translation() + dpos
        )
        palm = self.palm_position()
        lead_before = np.linalg.norm(self.goal.translation() - palm)
        lead_after = np.linalg.norm(candidate.translation() - palm)
        if lead_after > self.max_lead and lead_after > lead_before:
            return  # the hand lags (blocked or at a limit): hold the goal
        target = PalmTarget(self.side, tuple(candidate.translation().tolist()),
                            tuple(candidate.rotation().wxyz.tolist()))  # fmt: skip
        # Seeded at the commanded joints, not the measured ones: the step from the last solution is one
        # control period's motion, so the solve converges in a few iterations and ignores tracking lag.
        result = self.ik.solve(self._commanded_qpos(action), [target])
        if not result.reachable:
            return
        self.goal = candidate
        action[self._chunk : self._chunk + ARM_DOF] = [result.joint_targets[j] for j in self._arm_joints]

    def _commanded_qpos(self, action: np.ndarray) -> np.ndarray:
        """The measured state with the primary arm at ``action``'s joint targets."""
        qpos = self.env.data.qpos.copy()
        qpos[self._arm_qpos] = action[self._chunk : self._chunk + ARM_DOF]
        return qpos


def _clip_norm(vector: np.ndarray, limit: float) -> np.ndarray:
    norm = float(np.linalg.norm(vector))
    return vector * (limit / norm) if norm > limit else vector
