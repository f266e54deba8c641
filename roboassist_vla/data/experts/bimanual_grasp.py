"""The two-hand grasp expert for a two-hand class in :class:`~roboassist_vla.envs.tasks.GraspEnv`
(``ObjectClass.hands == 2``), as people carry them: the aluminium box with a hand under each end
handle, the folded surgical drape squeezed between two palms on its end faces (the class's
:class:`BimanualGraspStyle` ``grip``).

The same script and machinery as :class:`~roboassist_vla.data.experts.grasp.GraspExpert`, for both
palms at once: one :class:`~roboassist_vla.control.CartesianArmController` with a goal per side (one
IK solve moves both arms), the Inspire hands' servo targets from a
:class:`~roboassist_vla.control.HandController`, the seeded :class:`GraspTiming`:

1. ``reach``: both palms to waypoints above the pre-grasp poses (turned up for the handles, facing
   each other for the ends); the hands in their preshape (for the box, thumbs set as posts).
2. ``pregrasp``: down beside the two ends, outside them (for the box, below the handles).
3. ``approach``: in, each palm sliding under its handle (box) or to its end face (drape).
4. ``close``: the palms rise against the handles' undersides while the fingers curl up in front of
   the handles' front ends (box), or squeeze the end faces (drape); then settle.
5. ``lift``: both palms straight up, slower; ``hold`` keeps the lifted pose.

How each hand holds the object is the class's
:class:`~roboassist_vla.grasping.bimanual_styles.BimanualGraspStyle` (why these grips:
:mod:`roboassist_vla.grasping.bimanual_styles`). Poses are in the robot (pelvis) frame, from the
object's privileged pose in ``info``. Lengths in metres, angles in radians, times in control steps.
"""

from __future__ import annotations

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
from roboassist_vla.grasping.bimanual_styles import (
    BIMANUAL_STYLES,
    CARRY_POSTURE,
    POSTURE_COST,
    SIDES,
    BimanualGraspStyle,
    bimanual_palm_poses,
)

if TYPE_CHECKING:
    from roboassist_vla.envs.tasks import GraspEnv

# A phase also ends once the commanded poses are reached and both palms have moved slower than
# STILL_SPEED (m/s) for STILL_STEPS control steps (GraspTiming.max_phase_steps is the last resort).
STILL_SPEED = 0.01
STILL_STEPS = 5


class BimanualGraspExpert(ArmScriptExpert):
    """Scripted two-hand grasp-and-lift of ``env.target`` (a two-hand class) in a :class:`GraspEnv`
    whose action drives both arms (``arms="both"``).

    Args:
        env: the environment the expert drives (its model is used for IK; its state is privileged).
        style: overrides the class's :data:`BIMANUAL_STYLES` entry.
        timing: speeds and durations (:class:`GraspTiming`, as the one-hand expert's).
    """

    phases = ("reach", "pregrasp", "approach", "close", "lift", "hold")

    def __init__(
        self, env: GraspEnv, style: BimanualGraspStyle | None = None, timing: GraspTiming | None = None
    ) -> None:
        if env.layout.sides != SIDES:
            raise ValueError(f"env.arms={env.layout.arms!r}: the two-hand grasp needs 'both'")
        self.env = env
        self.style = style or BIMANUAL_STYLES[env.target]
        self.timing = timing or GraspTiming()
        robot = env.scene.robot
        self.ik = ArmIK(env.model, robot, ArmIKConfig(max_iterations=40, position_tolerance=0.02,
                                                      posture_cost=POSTURE_COST),
                        rest_pose=CARRY_POSTURE, mocap_source=env.data)  # fmt: skip
        self.hands = HandController(env.model, robot)
        self.arm = CartesianArmController(self.ik, CartesianArmConfig(dt=env.control_dt))
        self._arm_joints = {s: env.layout.arm_joints()[7 * i : 7 * i + 7] for i, s in enumerate(SIDES)}
        self._arm_qpos = np.array([env.model.joint(j).qposadr[0] for j in env.layout.arm_joints()])
        super().__init__()

    # ------------------------------------------------------------------------------------ episode
    def _on_reset(self) -> None:
        self._speed_scale = self._draw_speed()
        self._jitter = {s: self.rng.uniform(-1.0, 1.0, size=3) * np.asarray(self.style.jitter) for s in SIDES}
        self._draw_script()
        self._last_palms: np.ndarray | None = None
        self._still_steps = 0

    # ------------------------------------------------------------------------------------ geometry
    def palm_poses(
        self, info: dict[str, Any], out: float = 0.0, up: float = 0.0
    ) -> dict[str, tuple[np.ndarray, mink.SO3]]:
        """Side -> (palm point, orientation), robot frame (see :func:`bimanual_palm_poses`)."""
        obj = in_robot_frame(self.env.data, info["object_poses"][self.env.target])
        return bimanual_palm_poses(self.style, obj, out, up, self._jitter)

    def _set_goal(self, info: dict[str, Any]) -> None:
        qpos, style = self.env.data.qpos, self.style
        if self.phase in ("reach", "pregrasp", "approach", "close"):
            out = {"reach": style.pregrasp, "pregrasp": style.pregrasp, "close": -style.squeeze}.get(
                self.phase, 0.0
            )
            up = {"reach": self.timing.reach_height, "close": style.press}.get(self.phase, -style.below)
            for side, (point, palm) in self.palm_poses(info, out, up).items():
                self.arm.set_goal(qpos, PalmTarget(side, tuple(point.tolist()), tuple(palm.wxyz.tolist())))
        elif self.phase == "lift":  # straight up from the held goals, slower: the arms carry the box
            self.arm.cfg.max_speed = style.lift_speed * self._speed_scale
            for side in SIDES:
                goal = self.arm.goals[side]
                self.arm.goals[side] = mink.SE3.from_rotation_and_translation(
                    goal.rotation(), goal.translation() + np.array([0.0, 0.0, style.lift])
                )
        self._goal_set = True

    # ------------------------------------------------------------------------------------ control
    def act(self, obs: dict[str, Any], info: dict[str, Any]) -> np.ndarray:
        if not self._goal_set and self.phase not in ("hold", "done"):
            self._set_goal(info)
        self.steps_in_phase += 1
        if self.phase == "close":
            self._closure = min(1.0, self.steps_in_phase / self._close_steps)
        result = self.arm.step(self._commanded_qpos()) if self.arm.goals else None
        if result is not None and result.joint_targets:
            self._last_arm = np.array([result.joint_targets[j] for s in SIDES for j in self._arm_joints[s]])
        elif self._last_arm is None:  # hold where the arms are
            state = np.asarray(obs["agent_pos"], dtype=float)
            self._last_arm = np.concatenate([state[0:7], state[13:20]])
        pre = np.asarray(self.style.preshape)
        fractions = pre + (np.asarray(self.style.closed) - pre) * self._closure
        action = []
        for i, side in enumerate(SIDES):
            hand = list(self.hands.fraction_targets(side, fractions).values())
            action.append(np.concatenate([self._last_arm[7 * i : 7 * i + 7], hand]))
        self._maybe_advance()
        return np.concatenate(action).astype(np.float32)

    def _palm_error(self) -> float:
        """The larger distance (m) of a measured palm site from its goal; also counts the steps the
        palms have been still (:data:`STILL_SPEED`)."""
        qpos = self.env.data.qpos
        palms = np.array([self.arm.palm_in_world(qpos, s).translation() for s in SIDES])
        moved = (
            np.inf
            if self._last_palms is None
            else float(np.max(np.linalg.norm(palms - self._last_palms, axis=1)))
        )
        self._still_steps = self._still_steps + 1 if moved < STILL_SPEED * self.env.control_dt else 0
        self._last_palms = palms
        goals = np.array([self.arm.goals[s].translation() for s in SIDES])
        return float(np.max(np.linalg.norm(palms - goals, axis=1)))

    def _reached(self) -> bool:
        commanded = all(self.arm.at_goal(s, tolerance=1e-3) for s in SIDES)
        error = self._palm_error()
        # A palm the IK brings only near its goal (a best effort at the arm's reach) or that rests on
        # the object stops short of the goal: once it stands still, waiting longer gains nothing.
        return commanded and (error < self.timing.settle_error or self._still_steps >= STILL_STEPS)
