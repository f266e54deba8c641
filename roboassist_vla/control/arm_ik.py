"""Palm-site inverse kinematics for the G1's arms (and optionally the waist), with mink.

Targets are poses of a hand's grasp site (``<side>_hand_grasp_site``) in the **robot frame**
(:mod:`~roboassist_vla.control.robot_frame`: at the pelvis, x forward along its heading, y left, z up
against gravity; m, wxyz quaternion) at the current state. The solver runs
mink's differential IK on a kinematic copy of the robot at the measured state, moving only the chosen
arm joints (and the waist when asked): every other degree of freedom, the floating base included, is
held exactly by leaving it out of the QP. A posture task pulls the free joints toward the policy's
default arm pose so the solution is unique and natural. Joint limits, a per-iteration step limit and,
optionally, a margin between the forearm/hand geoms and named obstacle geoms (the table tops,
:class:`~roboassist_vla.control.obstacle_limit.ObstacleLimit`) are QP inequalities.

Each iteration is a damped Gauss-Newton step of the weighted task residual (the QP's own objective)
followed by a backtracking check: a step is halved until that residual decreases without entering
an obstacle margin, and the solve stops when no step helps. So the residual never increases: a
reachable target converges as before, and an unreachable one settles on a local best effort that a
repeated solve from it keeps (no flipping between two postures), moving little when the target
moves little. mink returns a best effort silently when a target is out of reach, so the residual is
checked here and an unreachable target is reported (:class:`IKResult.unreachable`, or raised with
``strict``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import mink
import mujoco
import numpy as np
import qpsolvers

from roboassist_vla.control.exceptions import ControlConfigError, UnreachableTarget
from roboassist_vla.control.obstacle_limit import ObstacleLimit
from roboassist_vla.control.robot_frame import heading_frame
from roboassist_vla.sim.hands import Side
from roboassist_vla.sim.robot import LEFT_ARM_JOINTS, RIGHT_ARM_JOINTS, WAIST_JOINTS, G1Model

BASE_BODY = "pelvis"  # the robot frame's origin and heading
# Backtracking of one iteration's step: tried at full length, then halved this many times.
_STEP_HALVINGS = 5
# A step must lower the weighted residual by at least this fraction of what its linear model predicts.
_SUFFICIENT_DECREASE = 1e-4
# A summed obstacle-margin violation below this (m) counts as none: mj_geomDistance's own precision.
_VIOLATION_TOLERANCE = 1e-4
# A step must lower the root of the weighted residual by at least this (m, ~ position error): a best
# effort in a flat valley would otherwise drift along it, far in joint space for no visible gain.
# 1e-5 was too coarse: a palm goal moving ~1 mm a tick under load (a grasped bottle lifted by the
# walking G1) stalled after 6.5 of 10 cm; 1e-6 lifts it and keeps the best effort stable (tested).
_STALL = 1e-6
ARM_JOINTS: dict[str, tuple[str, ...]] = {"left": LEFT_ARM_JOINTS, "right": RIGHT_ARM_JOINTS}


@dataclass(frozen=True)
class PalmTarget:
    """Where one palm site should be, in the robot frame.

    Attributes:
        side: ``"left"`` or ``"right"``.
        position: (x, y, z) in m.
        orientation: wxyz quaternion of the site frame, or ``None`` for position only.
    """

    side: Side
    position: tuple[float, float, float]
    orientation: tuple[float, float, float, float] | None = None

    def __post_init__(self) -> None:
        if self.side not in ("left", "right"):
            raise ControlConfigError("PalmTarget.side", self.side, "'left' or 'right'")
        if len(self.position) != 3 or not np.all(np.isfinite(self.position)):
            raise ControlConfigError("PalmTarget.position", self.position, "3 finite numbers (m)")
        if self.orientation is not None and not math.isclose(
            float(np.linalg.norm(self.orientation)), 1.0, abs_tol=1e-3
        ):
            raise ControlConfigError("PalmTarget.orientation", self.orientation, "a unit wxyz quaternion")


@dataclass
class ArmIKConfig:
    """Solver settings.

    Attributes:
        use_waist: let the three waist joints move too (reach past the arm alone).
        max_iterations: differential-IK iterations per solve.
        position_tolerance: residual (m) above which a target is reported unreachable.
        orientation_tolerance: residual (rad) above which an oriented target is unreachable.
        orientation_cost: weight of the orientation error (rad) relative to the position error (m).
        posture_cost: weight of the pull toward the default arm pose (regularisation).
        max_joint_speed: per-iteration step limit as a speed over ``dt`` (rad/s); keeps steps small.
        dt: the integration step of one iteration, s.
        damping: Levenberg-Marquardt damping of the QP.
        obstacle_geoms: geoms the forearms and hands must keep ``obstacle_margin`` from (e.g. the
            table tops, ``TableInfo.top_geom``); only the colliding forearm/hand geoms are kept clear.
        obstacle_margin: minimum distance to the obstacles, m.
        obstacle_gain: fraction of the gap to the margin one iteration may close, in (0, 1].
    """

    use_waist: bool = False
    max_iterations: int = 30
    position_tolerance: float = 0.01
    orientation_tolerance: float = 0.1
    orientation_cost: float = 0.3
    posture_cost: float = 1e-3
    max_joint_speed: float = 6.0
    dt: float = 0.05
    damping: float = 1e-4
    obstacle_geoms: tuple[str, ...] = ()
    obstacle_margin: float = 0.02
    obstacle_gain: float = 0.5

    def __post_init__(self) -> None:
        if self.max_iterations < 1:
            raise ControlConfigError("arm_ik.max_iterations", self.max_iterations, ">= 1")
        for name in ("position_tolerance", "orientation_tolerance", "max_joint_speed", "dt"):
            if not getattr(self, name) > 0.0:
                raise ControlConfigError(f"arm_ik.{name}", getattr(self, name), "> 0")
        for name in ("orientation_cost", "posture_cost", "damping", "obstacle_margin"):
            if not getattr(self, name) >= 0.0:
                raise ControlConfigError(f"arm_ik.{name}", getattr(self, name), ">= 0")
        if not 0.0 < self.obstacle_gain <= 1.0:
            raise ControlConfigError("arm_ik.obstacle_gain", self.obstacle_gain, "in (0, 1]")


@dataclass(frozen=True)
class IKResult:
    """A solve's outcome.

    Attributes:
        joint_targets: joint name -> angle (rad) for every joint the solve could move.
        position_error: side -> remaining position error, m.
        orientation_error: side -> remaining orientation error, rad (0 for position-only targets).
        iterations: iterations run.
        unreachable: sides whose residual exceeds the tolerances.
        clearance: smallest distance from a moving forearm/hand geom to an obstacle, m, capped at
            the detection distance (``obstacle_margin + 0.1``); ``inf`` with no obstacles configured.
    """

    joint_targets: dict[str, float]
    position_error: dict[str, float]
    orientation_error: dict[str, float]
    iterations: int
    unreachable: tuple[str, ...] = field(default=())
    clearance: float = math.inf

    @property
    def reachable(self) -> bool:
        return not self.unreachable


class ArmIK:
    """mink IK for the palm sites of a compiled G1 model (free or fixed base)."""

    def __init__(
        self,
        model: mujoco.MjModel,
        robot: G1Model,
        cfg: ArmIKConfig | None = None,
        rest_pose: Mapping[str, float] | None = None,
        mocap_source: mujoco.MjData | None = None,
    ) -> None:
        """``rest_pose``: joint -> angle the posture task pulls toward (e.g. the locomotion policy's
        default arm pose); joints not named are pulled toward their angle in the seed (least motion).

        ``mocap_source``: the simulation's ``MjData``, required when the pelvis is a mocap body (the
        per-skill task scenes): ``qpos`` does not hold a mocap body's pose, so before every solve the
        IK's own model copy takes the mocap poses from it (otherwise :meth:`base_pose` and the table
        distances of the collision limit would be those of the model's default pelvis placement).
        """
        self.cfg = cfg or ArmIKConfig()
        self.rest_pose = dict(rest_pose or {})
        self.model = model
        self.robot = robot
        self.configuration = mink.Configuration(model)
        if model.body_mocapid[model.body(BASE_BODY).id] >= 0 and mocap_source is None:
            raise ControlConfigError(
                "mocap_source", None, "the simulation's MjData: the pelvis is a mocap body"
            )
        self.mocap_source = mocap_source
        self.sites = {"left": robot.left_hand.palm_site, "right": robot.right_hand.palm_site}
        self._joint_id = {j: model.joint(j).id for j in (*WAIST_JOINTS, *LEFT_ARM_JOINTS, *RIGHT_ARM_JOINTS)}
        self.tasks = {
            side: mink.FrameTask(site, "site", position_cost=1.0, orientation_cost=0.0, lm_damping=1e-3)
            for side, site in self.sites.items()
        }
        self.posture = mink.PostureTask(model, cost=self.cfg.posture_cost)
        self._limited = model.jnt_limited.astype(bool) & (model.jnt_type == mujoco.mjtJoint.mjJNT_HINGE)
        self.joint_limit = mink.ConfigurationLimit(model)
        self._obstacles = [model.geom(name).id for name in self.cfg.obstacle_geoms]
        self._active_sets: dict[tuple[str, ...], _ActiveSet] = {}

    def moving_geoms(self, active: tuple[str, ...]) -> list[int]:
        """Colliding forearm and hand geoms (the elbow link and below) that ``active`` joints move."""
        model = self.model
        forearms = {model.joint(ARM_JOINTS[side][3]).bodyid[0] for side in ARM_JOINTS}
        movers = {model.joint(j).bodyid[0] for j in active}
        return [
            g
            for g in range(model.ngeom)
            if (model.geom_contype[g] or model.geom_conaffinity[g])
            and _has_ancestor(model, model.geom_bodyid[g], forearms)
            and _has_ancestor(model, model.geom_bodyid[g], movers)
        ]

    def active_joints(self, sides: Sequence[Side]) -> tuple[str, ...]:
        arms = tuple(j for side in ("left", "right") if side in sides for j in ARM_JOINTS[side])
        return (*WAIST_JOINTS, *arms) if self.cfg.use_waist else arms

    # --- frames ------------------------------------------------------------------------------
    def _update(self, qpos: np.ndarray) -> None:
        """The IK's configuration at ``qpos`` (and the simulation's mocap poses, see ``mocap_source``)."""
        if self.mocap_source is not None:
            self.configuration.data.mocap_pos[:] = self.mocap_source.mocap_pos
            self.configuration.data.mocap_quat[:] = self.mocap_source.mocap_quat
        self.configuration.update(qpos)

    def base_pose(self, qpos: np.ndarray) -> mink.SE3:
        """World pose of the robot frame at ``qpos``."""
        self._update(qpos)
        return self._robot_frame()

    def _robot_frame(self) -> mink.SE3:
        return heading_frame(self.configuration.get_transform_frame_to_world(BASE_BODY, "body"))

    def palm_pose(self, qpos: np.ndarray, side: Side) -> mink.SE3:
        """Pose of ``side``'s palm site in the robot frame at ``qpos``."""
        base = self.base_pose(qpos)
        return base.inverse() @ self.configuration.get_transform_frame_to_world(self.sites[side], "site")

    def delta_target(
        self, qpos: np.ndarray, side: Side, dpos: Sequence[float], drot: Sequence[float] = (0, 0, 0)
    ) -> PalmTarget:
        """Current palm pose moved by ``dpos`` (m), turned by axis-angle ``drot`` (rad); robot frame."""
        pose = self.palm_pose(qpos, side)
        rotation = mink.SO3.exp(np.asarray(drot, dtype=float)) @ pose.rotation()
        position = pose.translation() + np.asarray(dpos, dtype=float)
        return PalmTarget(side, tuple(position.tolist()), tuple(rotation.wxyz.tolist()))

    def apply(self, qpos: np.ndarray, result: IKResult) -> np.ndarray:
        """A copy of ``qpos`` (nq,) with ``result``'s joint targets put in."""
        q = np.array(qpos, dtype=float)
        for joint, angle in result.joint_targets.items():
            q[self.model.jnt_qposadr[self._joint_id[joint]]] = angle
        return q

    # --- solve -------------------------------------------------------------------------------
    def _seed(self, qpos: np.ndarray) -> np.ndarray:
        """``qpos`` with hinge joints clipped into range: settled joints can sit a hair outside, and
        a seed outside the limits makes the configuration-limit QP infeasible."""
        q = np.array(qpos, dtype=float)
        adr = self.model.jnt_qposadr[self._limited]
        lo, hi = self.model.jnt_range[self._limited].T
        q[adr] = np.clip(q[adr], lo, hi)
        return q

    def solve(self, qpos: np.ndarray, targets: Sequence[PalmTarget], strict: bool = False) -> IKResult:
        """Joint angles that bring the palm sites to ``targets`` from the state ``qpos`` (nq,).

        Deterministic: the same ``qpos`` and targets give the same result. An unreachable target gives
        the best effort reachable from ``qpos`` (a local minimum of the residual); solving again from
        that result returns it.

        Raises:
            UnreachableTarget: with ``strict``, when a residual exceeds the tolerances.
        """
        cfg = self.cfg
        sides = [t.side for t in targets]
        if not sides or len(set(sides)) != len(sides):
            raise ControlConfigError("targets", sides, "one or two targets, at most one per side")
        active = self.active_joints(sides)
        q = self._seed(qpos)
        self._update(q)
        base = self._robot_frame()

        tasks: list[mink.Task] = []
        for target in targets:
            task = self.tasks[target.side]
            rotation = mink.SO3(np.asarray(target.orientation)) if target.orientation else mink.SO3.identity()
            task.set_orientation_cost(cfg.orientation_cost if target.orientation else 0.0)
            task.set_target(
                base @ mink.SE3.from_rotation_and_translation(rotation, np.asarray(target.position))
            )
            tasks.append(task)
        posture_q = q.copy()
        for name, angle in self.rest_pose.items():
            posture_q[self.model.jnt_qposadr[self.model.joint(name).id]] = angle
        self.posture.set_target(posture_q)
        tasks.append(self.posture)

        free = self._active_set(active)
        merit, violation = self._merit(tasks, free.obstacles)
        iterations = 0
        while iterations < cfg.max_iterations:
            iterations += 1
            step, model_residual = self._qp_step(tasks, free)
            accepted = self._line_search(q, step, model_residual, merit, violation, tasks, free.obstacles)
            if accepted is None:  # no step lowers the residual enough: a (local) best effort, keep it
                self._update(q)
                break
            q, merit, violation = accepted
            pos_err, rot_err = self._residuals(targets)
            if max(pos_err.values()) < 1e-3 and max(rot_err.values()) < 1e-2:
                break
        pos_err, rot_err = self._residuals(targets)
        unreachable = tuple(
            t.side
            for t in targets
            if pos_err[t.side] > cfg.position_tolerance or rot_err[t.side] > cfg.orientation_tolerance
        )
        clearance = math.inf
        if free.obstacles is not None and free.obstacles.pairs:
            clearance = float(np.min(free.obstacles.distances(self.configuration.data)))
        result = IKResult(
            joint_targets={j: float(q[self.model.jnt_qposadr[self._joint_id[j]]]) for j in active},
            position_error=pos_err,
            orientation_error=rot_err,
            iterations=iterations,
            unreachable=unreachable,
            clearance=clearance,
        )
        if strict and unreachable:
            side = unreachable[0]
            raise UnreachableTarget(
                self.sites[side], pos_err[side], rot_err[side],
                f"{cfg.position_tolerance * 100:.1f} cm, {cfg.orientation_tolerance} rad",
            )  # fmt: skip
        return result

    def _active_set(self, active: tuple[str, ...]) -> _ActiveSet:
        """The free DoFs of ``active``, their step limit and their obstacle limit (cached)."""
        if active not in self._active_sets:
            model = self.model
            dofs = np.array(sorted(int(model.jnt_dofadr[self._joint_id[j]]) for j in active))
            velocity = mink.VelocityLimit(model, {j: self.cfg.max_joint_speed for j in active})
            obstacles = None
            if self._obstacles:
                obstacles = ObstacleLimit(
                    model, self.moving_geoms(active), self._obstacles,
                    minimum_distance=self.cfg.obstacle_margin,
                    detection_distance=self.cfg.obstacle_margin + 0.1, gain=self.cfg.obstacle_gain,
                )  # fmt: skip
            self._active_sets[active] = _ActiveSet(dofs, velocity, obstacles)
        return self._active_sets[active]

    def _qp_step(self, tasks: Sequence[mink.Task], free: _ActiveSet) -> tuple[np.ndarray, _LinearModel]:
        """One damped Gauss-Newton displacement (nv, zero off the free DoFs) under the limits, and the
        tasks' linearised weighted residual it was chosen by.

        The QP is mink's (``mink.build_ik``) restricted to the free DoFs: holding the other DoFs out
        of the problem is exact and keeps it small (7-17 variables instead of the model's nv).
        """
        cfg, conf, dofs = self.cfg, self.configuration, free.dofs
        jacobians, errors = [], []
        damping = cfg.damping
        for task in tasks:
            weighted_jacobian, weighted_error, mu = task.compute_qp_residual(conf)
            jacobians.append(weighted_jacobian[:, dofs])
            errors.append(weighted_error)
            damping += mu
        jacobian, error = np.vstack(jacobians), np.concatenate(errors)
        hessian = jacobian.T @ jacobian + damping * np.eye(len(dofs))
        gradient = -error @ jacobian
        limits: list[mink.Limit] = [self.joint_limit, free.velocity]
        if free.obstacles is not None:
            limits.append(free.obstacles)
        rows, bounds, restoring = [], [], []
        for limit in limits:
            constraint = limit.compute_qp_inequalities(conf, cfg.dt)
            if constraint.inactive:
                continue
            g = constraint.G[:, dofs]
            keep = np.any(g != 0.0, axis=1)  # rows of held DoFs only (e.g. a hand joint's range)
            rows.append(g[keep])
            bounds.append(constraint.h[keep])
            restoring.append(np.full(int(keep.sum()), limit is free.obstacles))
        g, h, restoring_rows = np.vstack(rows), np.concatenate(bounds), np.concatenate(restoring)
        dq = qpsolvers.solve_qp(hessian, gradient, g, h, solver="daqp")
        if dq is None:
            # A margin to restore that the other limits forbid this iteration: only forbid approaching.
            dq = qpsolvers.solve_qp(hessian, gradient, g, np.where(restoring_rows, np.maximum(h, 0), h),
                                    solver="daqp")  # fmt: skip
        step = np.zeros(self.model.nv)
        if dq is not None:
            step[dofs] = dq
        return step, _LinearModel(jacobian @ (dq if dq is not None else np.zeros(len(dofs))), error)

    def _line_search(
        self,
        q: np.ndarray,
        step: np.ndarray,
        linear: _LinearModel,
        merit: float,
        violation: float,
        tasks: Sequence[mink.Task],
        obstacles: ObstacleLimit | None,
    ) -> tuple[np.ndarray, float, float] | None:
        """The longest of ``step``, ``step / 2``, ... that lowers the residual enough (by ``_STALL`` and
        a fraction of the decrease its linear model predicts) without entering an obstacle margin, or
        that reduces a margin violation the seed starts with, as ``(q, merit, violation)``; None when
        none does."""
        scale = 1.0
        for _ in range(_STEP_HALVINGS + 1):
            q_try = q.copy()
            mujoco.mj_integratePos(self.model, q_try, step, scale)
            self._update(q_try)
            merit_try, violation_try = self._merit(tasks, obstacles)
            predicted = merit - linear.residual(scale)
            if violation > _VIOLATION_TOLERANCE:
                if violation_try < violation - _VIOLATION_TOLERANCE:
                    return q_try, merit_try, violation_try
            elif (
                violation_try <= _VIOLATION_TOLERANCE
                and math.sqrt(merit) - math.sqrt(merit_try) >= _STALL
                and merit - merit_try >= _SUFFICIENT_DECREASE * max(predicted, 0.0)
            ):
                return q_try, merit_try, violation_try
            scale /= 2.0
        return None

    def _merit(self, tasks: Sequence[mink.Task], obstacles: ObstacleLimit | None) -> tuple[float, float]:
        """(weighted task residual, summed obstacle-margin violation in m) at the current configuration:
        the residual is the QP objective's own, ``sum ||cost * error||^2``."""
        merit = 0.0
        for task in tasks:
            weighted = task.cost * task.compute_error(self.configuration)
            merit += float(weighted @ weighted)
        violation = obstacles.violation(self.configuration.data) if obstacles is not None else 0.0
        return merit, violation

    def _residuals(self, targets: Sequence[PalmTarget]) -> tuple[dict[str, float], dict[str, float]]:
        pos_err: dict[str, float] = {}
        rot_err: dict[str, float] = {}
        for target in targets:
            error = self.tasks[target.side].compute_error(self.configuration)  # (6,): position, rotation
            pos_err[target.side] = float(np.linalg.norm(error[:3]))
            rot_err[target.side] = float(np.linalg.norm(error[3:])) if target.orientation else 0.0
        return pos_err, rot_err


@dataclass(frozen=True)
class _ActiveSet:
    """What a solve moving one set of joints needs: their DoF indices, step limit, obstacle limit."""

    dofs: np.ndarray
    velocity: mink.VelocityLimit
    obstacles: ObstacleLimit | None


@dataclass(frozen=True)
class _LinearModel:
    """The tasks' weighted residual predicted along a step: ``|| scale * J dq - e ||^2``."""

    jacobian_step: np.ndarray
    error: np.ndarray

    def residual(self, scale: float) -> float:
        r = scale * self.jacobian_step - self.error
        return float(r @ r)


def _has_ancestor(model: mujoco.MjModel, body: int, ancestors: set[int]) -> bool:
    while body > 0:
        if body in ancestors:
            return True
        body = model.body_parentid[body]
    return False
