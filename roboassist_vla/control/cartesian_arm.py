"""Cartesian palm control: move each palm toward a goal pose at bounded speed, IK at every tick.

The end-effector interface for teleop and scripted experts. A goal is given in the robot frame at the
moment it is set (absolute, or as a delta of the current palm pose) and is then held fixed in the
**world**, so the palm keeps aiming at an object while the standing robot sways. At every control
tick the commanded pose moves toward the goal by at most ``max_speed * dt`` (m) and
``max_angular_speed * dt`` (rad, along the geodesic), and the IK is solved from the measured state:
small steps keep the arm's reaction forces, which the balance policy must absorb, small, and keep the
hand on a straight path (no sweep through a table that a joint-space interpolation would take).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import mink
import numpy as np

from roboassist_vla.control.arm_ik import ArmIK, IKResult, PalmTarget
from roboassist_vla.control.exceptions import ControlConfigError
from roboassist_vla.sim.hands import Side


@dataclass
class CartesianArmConfig:
    """Speed limits of the commanded palm pose (m/s, rad/s) and the control period (s)."""

    max_speed: float = 0.25
    max_angular_speed: float = 1.0
    dt: float = 0.02

    def __post_init__(self) -> None:
        for name in ("max_speed", "max_angular_speed", "dt"):
            if not getattr(self, name) > 0.0:
                raise ControlConfigError(f"cartesian_arm.{name}", getattr(self, name), "> 0")


class CartesianArmController:
    """Rate-limited world-frame palm goals on top of :class:`ArmIK`."""

    def __init__(self, ik: ArmIK, cfg: CartesianArmConfig | None = None) -> None:
        self.ik = ik
        self.cfg = cfg or CartesianArmConfig()
        self.goals: dict[Side, mink.SE3] = {}
        self.commanded: dict[Side, mink.SE3] = {}

    def palm_in_world(self, qpos: np.ndarray, side: Side) -> mink.SE3:
        return self.ik.base_pose(qpos) @ self.ik.palm_pose(qpos, side)

    def set_goal(self, qpos: np.ndarray, target: PalmTarget) -> None:
        """Aim ``target.side``'s palm at ``target`` (robot frame at ``qpos``), held fixed in the world.

        A position-only target keeps the palm's current orientation.
        """
        base = self.ik.base_pose(qpos)
        current = self.palm_in_world(qpos, target.side)
        rotation = (
            (base.rotation() @ mink.SO3(np.asarray(target.orientation)))
            if target.orientation
            else current.rotation()
        )
        self.goals[target.side] = mink.SE3.from_rotation_and_translation(
            rotation, base.apply(np.asarray(target.position, dtype=float))
        )
        self.commanded.setdefault(target.side, current)

    def move_by(
        self, qpos: np.ndarray, side: Side, dpos: Sequence[float], drot: Sequence[float] = (0, 0, 0)
    ) -> None:
        """Aim at the current palm pose moved by ``dpos`` (m) and turned by ``drot`` (rad), robot frame."""
        self.set_goal(qpos, self.ik.delta_target(qpos, side, dpos, drot))

    def release(self, side: Side) -> None:
        """Stop commanding ``side`` (its joints go back to whoever else commands them)."""
        self.goals.pop(side, None)
        self.commanded.pop(side, None)

    def at_goal(self, side: Side, tolerance: float = 1e-4) -> bool:
        """The commanded pose has reached the goal (the palm itself may still lag)."""
        error = (self.commanded[side].inverse() @ self.goals[side]).log()
        return float(np.linalg.norm(error)) < tolerance

    def step(self, qpos: np.ndarray) -> IKResult:
        """Advance every commanded pose one tick toward its goal and solve the IK from ``qpos``.

        With no goal set, nothing is commanded (empty joint targets).
        """
        cfg = self.cfg
        base = self.ik.base_pose(qpos)
        targets: list[PalmTarget] = []
        for side, goal in self.goals.items():
            now = self.commanded[side]
            dp = goal.translation() - now.translation()
            dr = (goal.rotation() @ now.rotation().inverse()).log()
            dp *= min(1.0, cfg.max_speed * cfg.dt / max(float(np.linalg.norm(dp)), 1e-12))
            dr *= min(1.0, cfg.max_angular_speed * cfg.dt / max(float(np.linalg.norm(dr)), 1e-12))
            now = mink.SE3.from_rotation_and_translation(
                mink.SO3.exp(dr) @ now.rotation(), now.translation() + dp
            )
            self.commanded[side] = now
            local = base.inverse() @ now
            targets.append(
                PalmTarget(side, tuple(local.translation().tolist()), tuple(local.rotation().wxyz.tolist()))
            )
        if not targets:
            return IKResult(joint_targets={}, position_error={}, orientation_error={}, iterations=0)
        return self.ik.solve(qpos, targets)
