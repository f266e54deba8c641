"""Robot self-filter: which points of a cloud lie on the robot's own body.

The robot's shape is known (its model, as a depth pipeline knows its URDF) and its pose comes from
forward kinematics of the joint encoders (``data.geom_xpos`` / ``geom_xmat``). Every geom of the
robot is bounded by its own box in the geom frame (MuJoCo's ``geom_aabb``: tight for primitives and
meshes alike); a point inside a box grown by :data:`MARGIN_M` is the robot, not an object. The
margin covers depth noise at silhouettes and the fingers' pads touching an object. World frame, m.
"""

from __future__ import annotations

import mujoco
import numpy as np

MARGIN_M = 0.012


class RobotSelfFilter:
    """Boxes of every geom of the robot whose root body is ``root_body`` in ``model``."""

    def __init__(self, model: mujoco.MjModel, root_body: str = "pelvis", margin_m: float = MARGIN_M) -> None:
        root = model.body_rootid[model.body(root_body).id]
        self.geoms = np.flatnonzero(model.body_rootid[model.geom_bodyid] == root)
        self._centre = model.geom_aabb[self.geoms, :3].astype(np.float32)
        self._half = (model.geom_aabb[self.geoms, 3:] + margin_m).astype(np.float32)

    def robot_mask(self, data: mujoco.MjData, points: np.ndarray) -> np.ndarray:
        """(N,) bool: which ``points`` (N, 3) lie on the robot."""
        p = np.asarray(points, np.float32).reshape(-1, 3)
        if p.size == 0:
            return np.zeros(0, bool)
        rot = data.geom_xmat[self.geoms].reshape(-1, 3, 3).astype(np.float32)
        centre = data.geom_xpos[self.geoms].astype(np.float32) + np.einsum("gij,gj->gi", rot, self._centre)
        # Only the geoms whose bounding sphere reaches the cloud's box are tested point by point.
        radius = np.linalg.norm(self._half, axis=1)
        lo, hi = p.min(axis=0), p.max(axis=0)
        near = np.all((centre + radius[:, None] >= lo) & (centre - radius[:, None] <= hi), axis=1)
        hit = np.zeros(len(p), bool)
        for g in np.flatnonzero(near):
            local = np.abs((p - centre[g]) @ rot[g])
            hit |= np.all(local <= self._half[g], axis=1)
        return hit
