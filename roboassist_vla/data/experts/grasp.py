"""The per-object grasp expert for :class:`~roboassist_vla.envs.tasks.GraspEnv`.

A script of phases on top of the control layer's palm IK (:class:`~roboassist_vla.control.ArmIK`
through the rate-limited :class:`~roboassist_vla.control.CartesianArmController`) and the Inspire
hand's servo presets (:class:`~roboassist_vla.control.HandController`):

1. ``reach``: palm up and over to a waypoint above the pre-grasp pose (clear of the table edge).
2. ``pregrasp``: down to the pre-grasp pose beside / above the object, hand open.
3. ``approach``: a straight move into the grasp pose (read from the object's pose at that moment).
4. ``close``: the hand closes to the class's grasp shape over a few steps, then settles.
5. ``lift``: straight up; ``hold`` keeps the lifted pose until the episode ends.

Poses are computed in the robot (pelvis) frame from the object's privileged pose (``info``). How to
grasp is the class's :class:`~roboassist_vla.grasping.styles.GraspStyle`
(:data:`~roboassist_vla.grasping.styles.GRASP_STYLES`); for an object turn out of its reach the
episode uses its ``alternate``, chosen once per episode from the object's yaw
(:func:`~roboassist_vla.grasping.styles.style_for`). Each episode's randomisation (grasp point jitter
of a few mm, arm speed, phase dwell times, closing time) comes from the seed of
:meth:`GraspExpert.reset`. Lengths in metres, angles in radians, times in control steps.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import mink
import numpy as np

from roboassist_vla.control import (
    ArmIK,
    ArmIKConfig,
    CartesianArmConfig,
    CartesianArmController,
    HandController,
    PalmTarget,
)
from roboassist_vla.control.robot_frame import in_robot_frame
from roboassist_vla.data.experts.arm_script import ArmScriptExpert, GraspTiming
from roboassist_vla.grasping.styles import GRASP_STYLES, GraspStyle, grasp_palm_pose, style_for

if TYPE_CHECKING:
    from roboassist_vla.envs.tasks import GraspEnv


class GraspExpert(ArmScriptExpert):
    """Scripted grasp-and-lift of ``env.target`` in a :class:`GraspEnv`.

    Args:
        env: the environment the expert drives (its model is used for IK; its state is privileged).
        style: overrides the class's :data:`GRASP_STYLES` entry.
        timing: speeds and durations.

    Attributes:
        episode_style: the grasp of this episode: ``style`` or, for an object turn out of its ``reach``,
            its ``alternate`` (:func:`style_for`, chosen from the object's pose at the first step).
    """

    phases = ("reach", "pregrasp", "approach", "close", "lift", "hold")

    def __init__(self, env: GraspEnv, style: GraspStyle | None = None, timing: GraspTiming | None = None):
        self.env = env
        self.side = env.layout.primary_side
        self.style = style or GRASP_STYLES[env.target]
        self.episode_style = self.style
        self.timing = timing or GraspTiming()
        robot = env.scene.robot
        self.ik = ArmIK(env.model, robot, ArmIKConfig(max_iterations=40, position_tolerance=0.02),
                        mocap_source=env.data)  # fmt: skip
        self.hands = HandController(env.model, robot)
        self.arm = CartesianArmController(self.ik, CartesianArmConfig(dt=env.control_dt))
        self._arm_joints = env.layout.arm_joints()
        self._arm_qpos = np.array([env.model.joint(j).qposadr[0] for j in self._arm_joints])
        super().__init__()

    # ------------------------------------------------------------------------------------ episode
    def _on_reset(self) -> None:
        self._draw_speed()
        self._jitter_draw = self.rng.uniform(-1.0, 1.0, size=3)  # scaled by the episode style's ``jitter``
        self._draw_script()
        self.episode_style = self.style
        self._style_chosen = False

    # ------------------------------------------------------------------------------------ geometry
    def object_pose(self, info: dict[str, Any]) -> mink.SE3:
        """The target's pose in the robot frame (privileged ``info``)."""
        return in_robot_frame(self.env.data, info["object_poses"][self.env.target])

    def grasp_pose(self, info: dict[str, Any]) -> tuple[np.ndarray, mink.SO3, mink.SO3]:
        """(grasp point, palm orientation, grasp frame) of the episode's grasp in the robot frame, from
        the object's pose."""
        style = self.episode_style
        return grasp_palm_pose(style, self.object_pose(info), self._jitter_draw * np.asarray(style.jitter))

    def _target(self, point: np.ndarray, rotation: mink.SO3) -> PalmTarget:
        return PalmTarget(self.side, tuple(point.tolist()), tuple(rotation.wxyz.tolist()))

    def _set_goal(self, info: dict[str, Any]) -> None:
        qpos, style = self.env.data.qpos, self.episode_style
        if self.phase == "close":
            if any(style.squeeze):
                frame = self.grasp_pose(info)[2]
                self._shift_goal(
                    self.ik.base_pose(qpos)
                    .rotation()
                    .apply(frame.apply(np.asarray(style.squeeze, dtype=float)))
                )
        elif self.phase in ("reach", "pregrasp", "approach"):
            point, palm, frame = self.grasp_pose(info)
            pre = point + frame.apply(np.asarray(style.pregrasp))
            if self.phase == "reach":
                goal = pre + np.array([0.0, 0.0, self.timing.reach_height])
            elif self.phase == "pregrasp":
                goal = pre
            else:
                goal = point
            self.arm.set_goal(qpos, self._target(goal, palm))
        elif self.phase == "lift":  # straight up from the held goal (keeps any squeeze)
            self._shift_goal(np.array([0.0, 0.0, style.lift]))
        self._goal_set = True

    def _shift_goal(self, world_offset: np.ndarray) -> None:
        """Move the palm goal by ``world_offset`` (m, the IK's world frame), keeping its orientation."""
        goal = self.arm.goals[self.side]
        self.arm.goals[self.side] = mink.SE3.from_rotation_and_translation(
            goal.rotation(), goal.translation() + np.asarray(world_offset, dtype=float)
        )

    # ------------------------------------------------------------------------------------ control
    def act(self, obs: dict[str, Any], info: dict[str, Any]) -> np.ndarray:
        if not self._style_chosen:  # the object's turn decides the grasp, once per episode
            self.episode_style = style_for(self.style, self.object_pose(info))
            self._style_chosen = True
        if not self._goal_set and self.phase not in ("hold", "done"):
            self._set_goal(info)
        self.steps_in_phase += 1
        if self.phase == "close":
            self._closure = min(1.0, self.steps_in_phase / self._close_steps)
        elif self.phase in ("lift", "hold"):
            self._closure = self.episode_style.hold_closure
        result = self.arm.step(self._commanded_qpos()) if self.arm.goals else None
        if result is not None and result.joint_targets:
            arm = np.array([result.joint_targets[j] for j in self._arm_joints])
            self._last_arm = arm
        elif self._last_arm is not None:
            arm = self._last_arm
        else:
            arm = np.asarray(obs["agent_pos"][:7], dtype=float).copy()  # hold where the arm is
            self._last_arm = arm
        pre = np.asarray(self.episode_style.preshape)
        fractions = pre + (np.asarray(self.episode_style.closed) - pre) * self._closure
        hand = np.array(list(self.hands.fraction_targets(self.side, fractions).values()))
        self._maybe_advance()
        return np.concatenate([arm, hand]).astype(np.float32)

    def _palm_error(self) -> float:
        """Distance (m) of the measured palm site from the goal."""
        goal = self.arm.goals[self.side].translation()
        return float(
            np.linalg.norm(self.arm.palm_in_world(self.env.data.qpos, self.side).translation() - goal)
        )

    def _reached(self) -> bool:
        return self.arm.at_goal(self.side, tolerance=1e-3) and self._palm_error() < self.timing.settle_error


@dataclass(frozen=True)
class EpisodeResult:
    """One expert episode: success, control steps run, wall time per step (ms), the last phase."""

    seed: int
    success: bool
    steps: int
    ms_per_step: float
    phase: str
    max_lift: float  # m
    #: With ``hold_steps``: the grasp predicate still met that many control steps after success
    #: (``None``: not checked, or no success to hold).
    held: bool | None = None


def run_episode(
    env: GraspEnv, expert: GraspExpert, seed: int, max_steps: int = 240, hold_steps: int = 0
) -> EpisodeResult:
    """Reset ``env`` and ``expert`` with ``seed`` and run until success or ``max_steps``; with
    ``hold_steps``, then on for that many control steps and check that the object is still held (the
    env's success is met at the lift itself, a carried object must stay in the hand)."""
    obs, info = env.reset(seed=seed)
    expert.reset(seed)
    success, steps, max_lift = False, 0, -1.0
    start = time.perf_counter()
    while steps < max_steps and not success:
        obs, _, success, truncated, info = env.step(expert.act(obs, info))
        steps += 1
        max_lift = max(max_lift, float(info["check"]["lift"]))
        if truncated:
            break
    ms = 1000.0 * (time.perf_counter() - start) / max(steps, 1)
    held = None
    if success and hold_steps:
        for _ in range(hold_steps):
            obs, _, _, _, info = env.step(expert.act(obs, info))
        held = bool(info["check"]["success"])
    return EpisodeResult(seed, bool(success), steps, ms, expert.phase, max_lift, held)
