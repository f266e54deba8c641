"""World-frame end-effector velocity → arm joint targets (resolved rate, damped least squares).

The L2 avoidance motion and the nominal handover approach are end-effector velocities (m/s,
world frame, :attr:`~roboassist_vla.safety.MotionCommand.ee_velocity`). One control tick of
``dt`` (s) turns v into joint position targets of the arm's 7 joints:

    Δq = Jᵀ (J Jᵀ + λ² I)⁻¹ v dt,      q* ← clip(q*_prev + Δq, joint range)

with J the 3×4 position Jacobian of the hand's grasp site (``mj_jacSite``) over the shoulder and elbow
joints at the measured state, and λ = 0.05 (damping near singularities); the wrist joints keep their
targets. A 3-D velocity over all 7 joints leaves a 4-D null space that the least-squares solution
spreads over the light wrist joints, which then swing and reverse at every stop-and-go of L2 (L3's
e^O latched on the wrist and shoulder-yaw in 3 of 5 supervised handovers); holding the wrist also
keeps the held object's orientation while avoiding. Integrating on the previous *target* (not the
measured q) keeps the PD's tracking lag from eating the motion; the first tick starts from the
measured q.
"""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np


class EEVelocityResolver:
    """Resolved-rate control of one arm's grasp site; :meth:`targets` runs once per tick."""

    def __init__(self, model: mujoco.MjModel, arm_joints: Sequence[str], site: str, damping: float = 0.05):
        self.model = model
        ids = [model.joint(j).id for j in arm_joints]
        self._moving = np.array(["wrist" not in j for j in arm_joints])  # the joints that avoid
        self._qadr = model.jnt_qposadr[ids].copy()
        self._dadr = model.jnt_dofadr[ids].copy()
        self._lo, self._hi = model.jnt_range[ids].T.copy()
        self._site = model.site(site).id
        self._jac_p = np.zeros((3, model.nv))
        self._damping2 = damping * damping
        self._target: np.ndarray | None = None

    def reset(self) -> None:
        """Forget the integrated target (the next call starts from the measured posture)."""
        self._target = None

    def targets(self, data: mujoco.MjData, ee_velocity: np.ndarray, dt: float) -> np.ndarray:
        base = data.qpos[self._qadr] if self._target is None else self._target
        mujoco.mj_jacSite(self.model, data, self._jac_p, None, self._site)
        jac = self._jac_p[:, self._dadr[self._moving]]
        dq = np.zeros(len(self._dadr))
        dq[self._moving] = jac.T @ np.linalg.solve(
            jac @ jac.T + self._damping2 * np.eye(3), np.asarray(ee_velocity) * dt
        )
        self._target = np.clip(base + dq, self._lo, self._hi)
        return self._target.copy()

    def site_position(self, data: mujoco.MjData) -> np.ndarray:
        return data.site_xpos[self._site].copy()
