"""End-effector commands to joint targets: the teleop processor of the simulated G1.

Each call integrates an :class:`~roboassist_vla.teleoperators.ee_command.EECommand` over one control
period into a palm **goal** held in the robot (pelvis) frame, solves the palm IK
(:class:`~roboassist_vla.control.ArmIK`, mink) for it from the measured state, and returns the
action of our layout (:mod:`roboassist_vla.envs.layout`): arm joint targets (rad) and hand servo
targets (rad), plus the base velocity for a moving-base task. What a dataset records is therefore the
same joint-target action a scripted expert produces.

A one-palm command drives the layout's primary palm; a two-palm command
(:class:`~roboassist_vla.teleoperators.bimanual_command.BimanualEECommand`) drives each palm of the
layout from its own part (both arms of ``arms="both"``: the two-hand classes), each palm with its own
goal and IK solve, so one palm blocked at a table does not stop the other.

The goal advances only while it stays reachable (IK residual within tolerance) and within
``max_lead`` of the measured palm: at a joint limit or against a table the goal stops instead of
running away, so reversing the command moves the hand at once.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import mink
import numpy as np

from roboassist_vla.control import ArmIK, ArmIKConfig, HandController, PalmTarget
from roboassist_vla.control.hand_control import OPEN, PRESETS, HandPreset
from roboassist_vla.teleoperators.bimanual_command import BimanualEECommand

if TYPE_CHECKING:
    from roboassist_vla.envs.base import RoboAssistEnv
    from roboassist_vla.teleoperators.ee_command import EECommand

ARM_DOF = 7
HAND_DOF = 6
SIDE_DOF = ARM_DOF + HAND_DOF


class EEVelocityControl:
    """Turns end-effector commands into the env's action vector for its arms and hands.

    Args:
        env: the environment (its model for the IK, its data for the measured state).
        max_linear_speed, max_angular_speed: commands are clipped to these norms, m/s and rad/s.
        max_lead: how far the goal may lead the measured palm, m.
        hand_preset: the hand shape of ``hand.closure = 1`` (a preset name or a :class:`HandPreset`).
        hand_open: the hand shape of ``hand.closure = 0`` (default open; a two-hand class's preshape,
            e.g. the box's thumbs set as posts); closures between blend the two linearly.
    """

    def __init__(
        self,
        env: RoboAssistEnv,
        max_linear_speed: float,
        max_angular_speed: float,
        max_lead: float,
        hand_preset: str | HandPreset,
        hand_open: str | HandPreset = OPEN,
    ) -> None:
        self.env = env
        self.side = env.layout.primary_side
        self.sides = env.layout.sides
        self.max_linear_speed = max_linear_speed
        self.max_angular_speed = max_angular_speed
        self.max_lead = max_lead
        self.hand_preset = hand_preset
        self._closed = np.asarray(_preset(hand_preset).fractions)
        self._open = np.asarray(_preset(hand_open).fractions)
        self.ik = ArmIK(
            env.model, env.scene.robot, ArmIKConfig(max_iterations=15, position_tolerance=0.02),
            mocap_source=env.data,
        )  # fmt: skip
        self.hands = HandController(env.model, env.scene.robot)
        model = env.model
        self._arm_joints = {s: [j for j in env.layout.arm_joints() if j.startswith(s)] for s in self.sides}
        self._arm_qpos = {
            s: np.array([model.jnt_qposadr[model.joint(j).id] for j in joints])
            for s, joints in self._arm_joints.items()
        }
        self._chunk = {s: SIDE_DOF * i for i, s in enumerate(self.sides)}
        self.goals: dict[str, mink.SE3] = {}
        self.action: np.ndarray | None = None

    @property
    def goal(self) -> mink.SE3 | None:
        """The primary palm's goal, robot frame (None before :meth:`reset`)."""
        return self.goals.get(self.side)

    def reset(self, action: np.ndarray) -> None:
        """Continue from ``action`` (e.g. the one holding the current pose, or the joint targets a
        replay or policy just sent): each goal becomes the palm pose of its arm's joint targets."""
        self.action = np.asarray(action, dtype=np.float32).copy()
        qpos = self._commanded_qpos(self.action)
        self.goals = {side: self.ik.palm_pose(qpos, side) for side in self.sides}

    def holding_action(self, closure: float, arm_targets: dict[str, float] | None = None) -> np.ndarray:
        """The action that holds every arm where it is measured (or at ``arm_targets``, joint -> rad,
        e.g. a held start's squeeze), the hands at ``closure`` and the base still."""
        action = np.zeros(self.env.action_space.shape, dtype=np.float32)
        for side in self.sides:
            chunk = self._chunk[side]
            if arm_targets is None:
                action[chunk : chunk + ARM_DOF] = self.env.data.qpos[self._arm_qpos[side]]
            else:
                action[chunk : chunk + ARM_DOF] = [arm_targets[j] for j in self._arm_joints[side]]
            action[chunk + ARM_DOF : chunk + SIDE_DOF] = self.hand_targets(side, closure)
        return action

    def hand_targets(self, side: str, closure: float) -> list[float]:
        """``side``'s hand servo targets (rad) at ``closure`` (0 = ``hand_open`` .. 1 = ``hand_preset``)."""
        fractions = self._open + (self._closed - self._open) * float(closure)
        return list(self.hands.fraction_targets(side, fractions).values())  # type: ignore[arg-type]

    def palm_position(self, side: str | None = None) -> np.ndarray:
        """The measured palm site position of ``side`` (default: the primary) in the robot frame, m."""
        return self.ik.palm_pose(self.env.data.qpos, side or self.side).translation()

    def __call__(self, command: EECommand | BimanualEECommand) -> np.ndarray:
        """The action vector for ``command`` over one control period (see the module docstring)."""
        if not self.goals or self.action is None:
            raise RuntimeError("EEVelocityControl.reset() must run before the first command")
        dt = self.env.control_dt
        action = self.action.copy()
        palms = (
            {side: command.palm(side) for side in self.sides}
            if isinstance(command, BimanualEECommand)
            else {self.side: command}
        )
        for side, palm in palms.items():
            v = _clip_norm(np.asarray(palm.linear, dtype=float), self.max_linear_speed)
            w = _clip_norm(np.asarray(palm.angular, dtype=float), self.max_angular_speed)
            if np.any(v) or np.any(w):
                self._advance(side, v * dt, w * dt, action)
            chunk = self._chunk[side]
            action[chunk + ARM_DOF : chunk + SIDE_DOF] = self.hand_targets(side, palm.hand_closure)
        if self.env.layout.base:
            action[-3:] = command.base
        self.action = action
        return action.copy()

    def _advance(self, side: str, dpos: np.ndarray, drot: np.ndarray, action: np.ndarray) -> None:
        goal = self.goals[side]
        candidate = mink.SE3.from_rotation_and_translation(
            mink.SO3.exp(drot) @ goal.rotation(), goal.translation() + dpos
        )
        palm = self.palm_position(side)
        lead_before = np.linalg.norm(goal.translation() - palm)
        lead_after = np.linalg.norm(candidate.translation() - palm)
        if lead_after > self.max_lead and lead_after > lead_before:
            return  # the hand lags (blocked or at a limit): hold the goal
        target = PalmTarget(side, tuple(candidate.translation().tolist()),  # type: ignore[arg-type]
                            tuple(candidate.rotation().wxyz.tolist()))  # fmt: skip
        # Seeded at the commanded joints, not the measured ones: the step from the last solution is one
        # control period's motion, so the solve converges in a few iterations and ignores tracking lag.
        result = self.ik.solve(self._commanded_qpos(action), [target])
        if not result.reachable:
            return
        self.goals[side] = candidate
        chunk = self._chunk[side]
        action[chunk : chunk + ARM_DOF] = [result.joint_targets[j] for j in self._arm_joints[side]]

    def _commanded_qpos(self, action: np.ndarray) -> np.ndarray:
        """The measured state with every arm at ``action``'s joint targets."""
        qpos = self.env.data.qpos.copy()
        for side in self.sides:
            chunk = self._chunk[side]
            qpos[self._arm_qpos[side]] = action[chunk : chunk + ARM_DOF]
        return qpos


def _preset(preset: str | HandPreset) -> HandPreset:
    return PRESETS[preset] if isinstance(preset, str) else preset


def _clip_norm(vector: np.ndarray, limit: float) -> np.ndarray:
    norm = float(np.linalg.norm(vector))
    return vector * (limit / norm) if norm > limit else vector
