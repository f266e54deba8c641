"""Joint-space PD for the G1's stock torque motors, computed in numpy each physics step.

The stock model has 29 torque motors (``ctrl`` in N m, clipped to their ``ctrlrange``); the hands
have their own position servos. Rather than change the robot model, the fixed-base controller
(:mod:`roboassist_vla.control.fixed_base_controller`) turns joint position targets into torques
here: tau = kp (q* - q) - kd dq, vectorised over the 29 joints. The per-skill task scenes
gravity-compensate the robot's bodies, so kp only has to resist inertia and contacts and the arm
tracks its targets closely without steady-state error. Gains are per joint group, in N m/rad and
N m s/rad, in the range of the real G1's arm and leg controllers.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from roboassist_vla.sim.robot import G1_BODY_JOINTS


@dataclass(frozen=True)
class PDGains:
    """(kp, kd) per joint group: legs, waist, shoulders + elbow, wrist roll, wrist pitch/yaw."""

    legs: tuple[float, float] = (150.0, 4.0)
    waist: tuple[float, float] = (200.0, 5.0)
    arm: tuple[float, float] = (60.0, 2.0)
    wrist_roll: tuple[float, float] = (30.0, 1.0)
    wrist: tuple[float, float] = (15.0, 0.5)

    def for_joint(self, joint: str) -> tuple[float, float]:
        if "hip" in joint or "knee" in joint or "ankle" in joint:
            return self.legs
        if joint.startswith("waist"):
            return self.waist
        if "wrist_roll" in joint:
            return self.wrist_roll
        if "wrist" in joint:
            return self.wrist
        return self.arm


class JointPD:
    """PD over the 29 body joints of ``model`` (in :data:`G1_BODY_JOINTS` order).

    Attributes:
        targets: (29,) position targets, rad; start at the model's reset pose.
    """

    def __init__(self, model: mujoco.MjModel, gains: PDGains | None = None) -> None:
        gains = gains or PDGains()
        joint_ids = [model.joint(j).id for j in G1_BODY_JOINTS]
        self.qpos_adr = np.array([model.jnt_qposadr[j] for j in joint_ids])
        self.dof_adr = np.array([model.jnt_dofadr[j] for j in joint_ids])
        self.actuator_ids = np.array([model.actuator(j).id for j in G1_BODY_JOINTS])
        kpkd = np.array([gains.for_joint(j) for j in G1_BODY_JOINTS])
        self.kp, self.kd = kpkd[:, 0], kpkd[:, 1]
        self.limit = model.actuator_ctrlrange[self.actuator_ids, 1].copy()
        self.joint_index = {j: i for i, j in enumerate(G1_BODY_JOINTS)}
        self.targets = np.zeros(len(G1_BODY_JOINTS))

    def hold_current(self, data: mujoco.MjData) -> None:
        """Target where the joints are now."""
        self.targets = data.qpos[self.qpos_adr].copy()

    def apply(self, data: mujoco.MjData) -> None:
        """Write the PD torques for the current state into ``data.ctrl``."""
        tau = self.kp * (self.targets - data.qpos[self.qpos_adr]) - self.kd * data.qvel[self.dof_adr]
        data.ctrl[self.actuator_ids] = np.clip(tau, -self.limit, self.limit)
