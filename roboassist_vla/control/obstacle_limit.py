"""Keep moving geoms (forearms, hands) a margin away from static obstacles (table tops): an IK limit.

A velocity-damper inequality on the signed distance ``d`` (m) of every (moving geom, obstacle) pair,
linearised at the current configuration: ``d + J_d dq >= d_min + (1 - gain) (d - d_min)``, i.e. one
iteration may close at most the fraction ``gain`` of the gap to the margin, and a pair already
inside the margin is pushed out by ``gain`` of its violation. ``dq`` is a joint displacement (rad),
the QP variable of mink's differential IK.

Why not ``mink.CollisionAvoidanceLimit`` (mink 1.3.0): its bound is ``gain (d - d_min) / dt``, a
speed, while the QP's variable is a displacement, so with the IK's ``dt = 0.05 s`` it lets a geom close
20x the allowed gap in one iteration (palm targets below a table top ended 3-6 cm inside it), and
inside the margin its bound is 0 (no push back out). It also ignores geoms whose collision bits do
not meet the obstacle's. Here the bound has the displacement's unit, a violated margin is restoring,
and :meth:`ObstacleLimit.violation` lets the solver reject a step whose linearisation error (a
rotating hand) still ended inside the margin.

Distances come from ``mujoco.mj_geomDistance`` except for box-box pairs (the palm against a table
top): MuJoCo 3.11's box-box distance returns 0 for some tilted boxes 7-15 cm apart, so there the
moving box's 8 corners and 12 edge midpoints are measured against the obstacle box analytically:
exact when a corner is the closest feature (a hand above a table top), never below the true distance,
and above it only where the middle of an edge is closest (by at most the edge's rise over a quarter
of its length, e.g. beside a table's edge).
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence

import mink
import mujoco
import numpy as np

from roboassist_vla.control.exceptions import ControlConfigError


class ObstacleLimit(mink.Limit):
    """Signed-distance margin between ``moving`` geoms and ``obstacles`` (geom ids), as QP rows.

    Args:
        model: the compiled model (obstacle poses are read from the configuration's data, so a table
            moved by randomization in ``model`` is seen).
        moving: geoms attached to the bodies the IK moves.
        obstacles: static geoms to keep clear of.
        minimum_distance: the margin ``d_min``, m.
        detection_distance: pairs farther apart than this are skipped (no row), m; must exceed the
            largest distance one IK iteration can move a geom, or a geom could jump the margin
            unseen (the solver's step check still rejects such a step).
        gain: fraction in (0, 1] of the gap to the margin one iteration may close.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        moving: Sequence[int],
        obstacles: Sequence[int],
        minimum_distance: float,
        detection_distance: float,
        gain: float = 0.5,
    ) -> None:
        if not 0.0 < gain <= 1.0:
            raise ControlConfigError("obstacle_limit.gain", gain, "in (0, 1]")
        if not detection_distance > minimum_distance:
            raise ControlConfigError("obstacle_limit.detection_distance", detection_distance, "> the margin")
        self.model = model
        self.pairs = [(int(a), int(b)) for a in moving for b in obstacles]
        self.minimum_distance = minimum_distance
        self.detection_distance = detection_distance
        self.gain = gain
        self._fromto = np.zeros(6)
        self._jac_a = np.zeros((3, model.nv))
        self._jac_b = np.zeros((3, model.nv))
        box = mujoco.mjtGeom.mjGEOM_BOX
        self._box_box = [bool(model.geom_type[a] == box and model.geom_type[b] == box) for a, b in self.pairs]
        pairs = np.array(self.pairs, dtype=int).reshape(-1, 2)
        self._first, self._second = pairs[:, 0], pairs[:, 1]
        self._reach = model.geom_rbound[self._first] + model.geom_rbound[self._second] + detection_distance

    def _near(self, data: mujoco.MjData) -> np.ndarray:
        """Indices of the pairs whose bounding spheres come within the detection distance (the rest
        are farther: a table across the room costs nothing)."""
        gap = np.linalg.norm(data.geom_xpos[self._first] - data.geom_xpos[self._second], axis=1)
        return np.flatnonzero(gap < self._reach)

    def _distance(self, data: mujoco.MjData, index: int, fromto: np.ndarray | None) -> float:
        """Signed distance of pair ``index`` (m), capped at the detection distance; witness points
        (moving geom's, obstacle's) into ``fromto`` when given."""
        a, b = self.pairs[index]
        if not self._box_box[index]:
            return mujoco.mj_geomDistance(self.model, data, a, b, self.detection_distance, fromto)
        points = (
            data.geom_xpos[a] + _BOX_SAMPLES * self.model.geom_size[a] @ data.geom_xmat[a].reshape(3, 3).T
        )
        d, nearest = _box_signed_distance(points, data.geom_xpos[b], data.geom_xmat[b].reshape(3, 3),
                                          self.model.geom_size[b])  # fmt: skip
        closest = int(np.argmin(d))
        if fromto is not None:
            fromto[:3], fromto[3:] = points[closest], nearest[closest]
        return min(float(d[closest]), self.detection_distance)

    def distances(self, data: mujoco.MjData) -> np.ndarray:
        """Signed distance of every pair (m; negative = penetration), capped at the detection distance."""
        distances = np.full(len(self.pairs), self.detection_distance)
        for index in self._near(data):
            distances[index] = self._distance(data, index, None)
        return distances

    def violation(self, data: mujoco.MjData) -> float:
        """Sum over pairs of how far each is inside the margin, m (0 when every pair keeps it)."""
        if not self.pairs:
            return 0.0
        return float(np.sum(np.maximum(self.minimum_distance - self.distances(data), 0.0)))

    def compute_qp_inequalities(self, configuration: mink.Configuration, dt: float) -> mink.Constraint:
        """Rows ``G dq <= h`` (``dq`` in the tangent space, nv) for the pairs within detection range."""
        del dt  # the bound is on the displacement of this iteration, not on a speed
        data = configuration.data
        rows, bounds = [], []
        for index in self._near(data):
            a, b = self.pairs[index]
            d = self._distance(data, index, self._fromto)
            if d >= self.detection_distance:
                continue
            gradient = self._distance_gradient(data, a, b, d)
            if gradient is None:
                continue
            # d + gradient . dq >= d_min + (1 - gain) (d - d_min)  <=>  -gradient . dq <= gain (d - d_min)
            rows.append(-gradient)
            bounds.append(self.gain * (d - self.minimum_distance))
        if not rows:
            return mink.Constraint()
        return mink.Constraint(G=np.array(rows), h=np.array(bounds))

    def _distance_gradient(self, data: mujoco.MjData, a: int, b: int, d: float) -> np.ndarray | None:
        """d(signed distance)/dq (nv,) from the witness points in ``_fromto`` (``a``'s, then ``b``'s)."""
        model = self.model
        p_a, p_b = self._fromto[:3], self._fromto[3:]
        direction = p_b - p_a
        length = float(np.linalg.norm(direction))
        if length < 1e-9:  # touching exactly: no witness direction, the next iteration will have one
            return None
        # From a's witness point to b's; when they penetrate, that points into the overlap, so flip.
        normal = direction / length * (1.0 if d >= 0.0 else -1.0)
        mujoco.mj_jac(model, data, self._jac_a, None, p_a, model.geom_bodyid[a])
        mujoco.mj_jac(model, data, self._jac_b, None, p_b, model.geom_bodyid[b])
        return normal @ (self._jac_b - self._jac_a)


# A box's corners and edge midpoints in units of its half sizes (20, 3).
_BOX_SAMPLES = np.array(
    [p for p in itertools.product((-1.0, 0.0, 1.0), repeat=3) if sum(c == 0.0 for c in p) <= 1]
)


def _box_signed_distance(
    points: np.ndarray, center: np.ndarray, rotation: np.ndarray, half: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Signed distance (m, negative inside) of world ``points`` (n, 3) to a box, and the nearest
    point of its surface to each (n, 3)."""
    local = (points - center) @ rotation
    excess = np.abs(local) - half
    outside = np.linalg.norm(np.maximum(excess, 0.0), axis=1)
    inside = np.minimum(excess.max(axis=1), 0.0)
    surface = np.clip(local, -half, half)
    # A point inside is nearest to the face it is closest to: move that coordinate onto the face.
    for i in np.flatnonzero(inside < 0.0):
        axis = int(np.argmax(excess[i]))
        surface[i, axis] = np.copysign(half[axis], local[i, axis])
    return outside + inside, center + surface @ rotation.T
