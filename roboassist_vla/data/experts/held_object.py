"""The common machinery of the experts that start with an object in a closed grasp and let it go
(:class:`~roboassist_vla.data.experts.place.PlaceExpert`, :class:`~roboassist_vla.data.experts.handover.
HandoverExpert`).

The environment starts with the object held in its class's grasp
(:mod:`roboassist_vla.envs.in_hand`); the expert moves the *object* by moving the palm: a goal for the
object's origin (robot frame) becomes a palm goal shifted by the same amount from the palm's measured
pose, the palm's orientation held at the grasp's. Motion runs through the rate-limited
:class:`~roboassist_vla.control.CartesianArmController` on :class:`~roboassist_vla.control.ArmIK`, the
fingers through :class:`~roboassist_vla.control.HandController` fractions, from the class's closed shape
(:data:`~roboassist_vla.grasping.styles.GRASP_STYLES`) to open. Each episode's randomisation (arm
speed, dwell and opening times, target noise) comes from the seed of :meth:`reset`. Lengths in metres,
times in control steps; "robot frame" is :mod:`~roboassist_vla.control.robot_frame` (the level
pelvis of the per-skill tasks).
"""

from __future__ import annotations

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
from roboassist_vla.control.robot_frame import in_robot_frame, robot_frame_pose
from roboassist_vla.data.experts.base import ScriptedExpert
from roboassist_vla.grasping.styles import GRASP_STYLES, grasp_palm_pose
from roboassist_vla.sim.hands.base import palm_normal_sign

if TYPE_CHECKING:
    from roboassist_vla.envs.tasks import HandoverEnv, PlaceEnv


@dataclass
class ReleaseTiming:
    """Speeds, durations and noise; each episode scales the speeds by a seeded factor (``variation``)."""

    speed: float = 0.25  # m/s of the commanded palm
    angular_speed: float = 1.5  # rad/s
    dwell: tuple[int, int] = (2, 6)  # steps to wait at a reached goal (min, max)
    open_steps: tuple[int, int] = (8, 14)  # steps over which the hand opens
    settle_steps: tuple[int, int] = (4, 8)  # steps to wait with the hand open before retracting
    max_phase_steps: int = 60
    settle_error: float = 0.008  # a goal counts as reached when the palm is this close to it, m
    variation: float = 0.2  # speeds are scaled by a factor in [1 - v, 1 + v]
    target_noise: float = 0.01  # max noise of the release point per horizontal axis, m
    retract: float = 0.08  # how far the open hand backs off the object (the grasp's pre-grasp line), m
    lift: float = 0.05  # and how far up, m
    tip: tuple[float, float] = (1.1, 1.3)  # palm start: how far the palm rolls over to let go (min, max), rad
    tip_speed: float = 0.6  # rad/s of that roll: slow, so the object slides off instead of being thrown


class HeldObjectExpert(ScriptedExpert):
    """Base of the release experts: subclasses define :attr:`phases`, :meth:`_set_goal` (the goal of
    each motion phase) and may override :meth:`_phase_finished`.

    Args:
        env: a :class:`PlaceEnv` or :class:`HandoverEnv` (``env.held`` is the held class).
        timing: speeds, durations and noise.
    """

    phases: tuple[str, ...] = ()
    # Phases in which the hand opens (from the closed grasp) and after which it stays open.
    release_phase = "release"

    def __init__(self, env: PlaceEnv | HandoverEnv, timing: ReleaseTiming | None = None) -> None:
        self.env = env
        self.side = env.layout.primary_side
        self.style = GRASP_STYLES[env.held]
        self.timing = timing or ReleaseTiming()
        robot = env.scene.robot
        self.ik = ArmIK(env.model, robot, ArmIKConfig(max_iterations=15, position_tolerance=0.02),
                        mocap_source=env.data)  # fmt: skip
        self.hands = HandController(env.model, robot)
        self.arm = CartesianArmController(self.ik, CartesianArmConfig(dt=env.control_dt))
        self._arm_joints = env.layout.arm_joints()
        super().__init__()

    # ------------------------------------------------------------------------------------ episode
    def _on_reset(self) -> None:
        t, rng = self.timing, self.rng
        scale = self._speed_scale = 1.0 + rng.uniform(-t.variation, t.variation)
        self.arm = CartesianArmController(
            self.ik,
            CartesianArmConfig(max_speed=t.speed * scale, max_angular_speed=t.angular_speed * scale,
                               dt=self.env.control_dt),
        )  # fmt: skip
        self._dwell = int(rng.integers(t.dwell[0], t.dwell[1] + 1))
        self._open_steps = int(rng.integers(t.open_steps[0], t.open_steps[1] + 1))
        self._settle_steps = int(rng.integers(t.settle_steps[0], t.settle_steps[1] + 1))
        self._noise = np.r_[rng.uniform(-1.0, 1.0, 2) * t.target_noise, 0.0]
        self._tip = float(rng.uniform(*t.tip))
        self._opening = 0.0
        self._goal_set = False
        self._palm_rotation: mink.SO3 | None = None  # the grasp's palm orientation, robot frame
        self._last_arm: np.ndarray | None = None
        self._draw()

    def _draw(self) -> None:
        """Subclass hook: more seeded draws (after the common ones)."""

    # ------------------------------------------------------------------------------------ geometry
    def object_pose(self, info: dict[str, Any]) -> mink.SE3:
        """The held object's pose in the robot frame (privileged)."""
        return in_robot_frame(self.env.data, info["object_poses"][self.env.held])

    def to_robot(self, world_point: np.ndarray) -> np.ndarray:
        """A world point (m) in the robot frame."""
        return robot_frame_pose(self.env.data).inverse().apply(np.asarray(world_point, dtype=float))

    @property
    def grasped(self) -> bool:
        """The episode started with the object in a closed grasp (else: lying on the open palm)."""
        start = self.env.held_start
        return start is not None and start.kind == "grasp"

    def palm(self) -> mink.SE3:
        """The measured palm site pose, robot frame."""
        return self.ik.palm_pose(self.env.data.qpos, self.side)

    def _aim_palm(self, point: np.ndarray, rotation: mink.SO3 | None = None) -> None:
        rotation = rotation or self._palm_rotation
        assert rotation is not None
        target = PalmTarget(self.side, tuple(np.asarray(point).tolist()), tuple(rotation.wxyz.tolist()))
        self.arm.set_goal(self.env.data.qpos, target)

    def tip_palm(self) -> None:
        """Roll the palm-up hand over about the robot's x axis (toward the body's midline), in place, so
        the object slides off its inner edge."""
        sign = -1.0 if self.side == "right" else 1.0
        assert self._palm_rotation is not None
        self.arm.cfg.max_angular_speed = self.timing.tip_speed * self._speed_scale
        self._aim_palm(
            self.palm().translation(), mink.SO3.from_x_radians(sign * self._tip) @ self._palm_rotation
        )

    def begin_release(self) -> None:
        """The release motion: the closed grasp opens (in :meth:`act`); the palm tips over."""
        if not self.grasped:
            self.tip_palm()

    def move_object_to(self, info: dict[str, Any], target: np.ndarray) -> None:
        """Aim the palm so that the object's origin goes to ``target`` (robot frame, m), assuming it
        stays where it is in the hand."""
        shift = np.asarray(target, dtype=float) - self.object_pose(info).translation()
        self._aim_palm(self.palm().translation() + shift)

    def move_object_pose_to(self, info: dict[str, Any], target: mink.SE3) -> None:
        """Aim the palm so that the object's pose becomes ``target`` (robot frame), assuming it stays
        where it is in the hand; later goals keep the palm orientation this one turns to."""
        palm = target @ (self.object_pose(info).inverse() @ self.palm())
        self._palm_rotation = palm.rotation()
        self._aim_palm(palm.translation())

    def palm_normal(self) -> np.ndarray:
        """The unit normal the palm faces (toward a held object), robot frame."""
        d = self.env.data
        geom = d.geom(f"{self.side}_hand_palm_geom")
        world = geom.xmat.reshape(3, 3)[:, 1] * palm_normal_sign(self.side)  # type: ignore[arg-type]
        return robot_frame_pose(d).rotation().inverse().apply(world)

    def move_palm_by(self, shift: np.ndarray) -> None:
        """Aim the palm ``shift`` (robot frame, m) from where it is."""
        self._aim_palm(self.palm().translation() + np.asarray(shift, dtype=float))

    def retract_shift(self, info: dict[str, Any]) -> np.ndarray:
        """Backing off the released object, robot frame, m: an open grasp along its pre-grasp line (away
        from the object) and up; a tipped palm straight up."""
        if not self.grasped:
            return np.array([0.0, 0.0, self.timing.lift + self.timing.retract / 2.0])
        _, _, frame = grasp_palm_pose(self.style, self.object_pose(info))
        away = np.asarray(self.style.pregrasp, dtype=float)
        away = frame.apply(away / max(float(np.linalg.norm(away)), 1e-9))
        return away * self.timing.retract + np.array([0.0, 0.0, self.timing.lift])

    # ------------------------------------------------------------------------------------ control
    def _set_goal(self, info: dict[str, Any]) -> None:
        """Set the arm goal of the current phase (called once when the phase starts)."""
        raise NotImplementedError

    def _phase_finished(self, info: dict[str, Any], reached: bool) -> bool:
        """Whether the current phase is over (default: motion reached and dwelt, or timed out)."""
        n = self.steps_in_phase
        if self.phase == self.release_phase and self.grasped:
            return n >= self._open_steps + self._settle_steps
        if self.phase == self.release_phase:  # the palm has rolled over, and the object had time to slide
            return (reached and n >= self._settle_steps) or n >= self.timing.max_phase_steps
        return (reached and n >= self._dwell) or n >= self.timing.max_phase_steps

    def act(self, obs: dict[str, Any], info: dict[str, Any]) -> np.ndarray:
        if self._palm_rotation is None:
            self._palm_rotation = self.palm().rotation()
        if not self._goal_set and not self.done:
            self._set_goal(info)
            self._goal_set = True
        self.steps_in_phase += 1
        if not self.grasped:
            self._opening = 1.0  # the palm start's hand is open throughout
        elif self.phase == self.release_phase:
            self._opening = min(1.0, self.steps_in_phase / self._open_steps)
        result = self.arm.step(self.env.data.qpos) if self.arm.goals else None
        if result is not None and result.joint_targets:
            self._last_arm = np.array([result.joint_targets[j] for j in self._arm_joints])
        elif self._last_arm is None:
            self._last_arm = np.asarray(obs["agent_pos"][:7], dtype=float).copy()  # hold where the arm is
        hand = self.hand_targets()
        if not self.done and self._phase_finished(info, self._reached()):
            self.advance()
            self._goal_set = False
        return np.concatenate([self._last_arm, hand]).astype(np.float32)

    def hand_targets(self) -> np.ndarray:
        """The hand's servo targets: the shape it holds the object with, opened by ``_opening``."""
        held = getattr(self.env.held_start, "hand_fractions", None)
        closed = np.asarray(self.style.closed if held is None else held, dtype=float)
        return np.array(list(self.hands.fraction_targets(self.side, closed * (1.0 - self._opening)).values()))

    def _reached(self) -> bool:
        if self.side not in self.arm.goals:
            return True
        goal = self.arm.goals[self.side].translation()
        error = np.linalg.norm(self.arm.palm_in_world(self.env.data.qpos, self.side).translation() - goal)
        return self.arm.at_goal(self.side, tolerance=1e-3) and float(error) < self.timing.settle_error
