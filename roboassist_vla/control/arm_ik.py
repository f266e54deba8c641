"""Palm-site inverse kinematics for the G1's arms (and optionally the waist), with mink.

Targets are poses of a hand's grasp site (``<side>_hand_grasp_site``) in the **robot frame**: the
pelvis frame at the current state (x forward, y left, z up; m, wxyz quaternion). The solver runs
mink's differential IK to convergence on a kinematic copy of the robot at the measured state, moving
only the chosen arm joints (and the waist when asked): every other degree of freedom, the floating
base included, is frozen exactly through a :class:`mink.DofFreezingTask` equality constraint. A
posture task pulls the free joints toward the policy's default arm pose so the solution is unique and
natural. Joint limits, a per-iteration velocity limit and, optionally, collision avoidance against
named obstacle geoms (the tables) are QP inequalities. The collision limit is mink's linearised
velocity bound: measured on a table top, the fingers still ended up to ~1-2 cm inside it, and geoms
that do not collide (contype/conaffinity 0) are ignored by it, so treat it as a soft guard.

mink returns a best effort silently when a target is out of reach, so the residual is checked here
and an unreachable target is reported (:class:`IKResult.unreachable`, or raised with ``strict``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import mink
import mujoco
import numpy as np

from roboassist_vla.control.exceptions import ControlConfigError, UnreachableTarget
from roboassist_vla.sim.hands import Side
from roboassist_vla.sim.robot import LEFT_ARM_JOINTS, RIGHT_ARM_JOINTS, WAIST_JOINTS, G1Model

BASE_BODY = "pelvis"  # the robot frame
ARM_JOINTS: dict[str, tuple[str, ...]] = {"left": LEFT_ARM_JOINTS, "right": RIGHT_ARM_JOINTS}


@dataclass(frozen=True)
class PalmTarget:
    """Where one palm site should be, in the robot (pelvis) frame.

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
        obstacle_geoms: geoms the arms and hands must keep ``obstacle_margin`` from (e.g. table tops).
        obstacle_margin: minimum distance to the obstacles, m.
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

    def __post_init__(self) -> None:
        if self.max_iterations < 1:
            raise ControlConfigError("arm_ik.max_iterations", self.max_iterations, ">= 1")
        for name in ("position_tolerance", "orientation_tolerance", "max_joint_speed", "dt"):
            if not getattr(self, name) > 0.0:
                raise ControlConfigError(f"arm_ik.{name}", getattr(self, name), "> 0")
        for name in ("orientation_cost", "posture_cost", "damping", "obstacle_margin"):
            if not getattr(self, name) >= 0.0:
                raise ControlConfigError(f"arm_ik.{name}", getattr(self, name), ">= 0")


@dataclass(frozen=True)
class IKResult:
    """A solve's outcome.

    Attributes:
        joint_targets: joint name -> angle (rad) for every joint the solve could move.
        position_error: side -> remaining position error, m.
        orientation_error: side -> remaining orientation error, rad (0 for position-only targets).
        iterations: iterations run.
        unreachable: sides whose residual exceeds the tolerances.
    """

    joint_targets: dict[str, float]
    position_error: dict[str, float]
    orientation_error: dict[str, float]
    iterations: int
    unreachable: tuple[str, ...] = field(default=())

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
        self.limits: list[mink.Limit] = [mink.ConfigurationLimit(model)]
        self._constraints: dict[tuple[str, ...], tuple[mink.DofFreezingTask, mink.VelocityLimit]] = {}
        if self.cfg.obstacle_geoms:
            self.limits.append(self._collision_limit())

    def _collision_limit(self) -> mink.CollisionAvoidanceLimit:
        arm_bodies = {self.model.joint(j).bodyid[0] for side in ARM_JOINTS for j in ARM_JOINTS[side][3:]}
        # Forearm, wrist and hand geoms that collide: what can hit a table top while reaching.
        geoms = [
            g for g in range(self.model.ngeom) if self.model.geom_contype[g] or self.model.geom_conaffinity[g]
        ]
        moving = [g for g in geoms if _has_ancestor(self.model, self.model.geom_bodyid[g], arm_bodies)]
        obstacles = [self.model.geom(name).id for name in self.cfg.obstacle_geoms]
        return mink.CollisionAvoidanceLimit(
            self.model, [(moving, obstacles)], minimum_distance_from_collisions=self.cfg.obstacle_margin,
            collision_detection_distance=self.cfg.obstacle_margin + 0.1,
        )  # fmt: skip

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
        """World pose of the robot frame (pelvis) at ``qpos``."""
        self._update(qpos)
        return self.configuration.get_transform_frame_to_world(BASE_BODY, "body")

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
        base = self.configuration.get_transform_frame_to_world(BASE_BODY, "body")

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

        frozen, velocity = self._active_set(active)
        limits = [*self.limits, velocity]

        iterations = 0
        while iterations < cfg.max_iterations:
            iterations += 1
            v = mink.solve_ik(
                self.configuration,
                tasks,
                cfg.dt,
                "daqp",
                damping=cfg.damping,
                limits=limits,
                constraints=[frozen],
            )
            self.configuration.integrate_inplace(v, cfg.dt)
            pos_err, rot_err = self._residuals(targets)
            if max(pos_err.values()) < 1e-3 and max(rot_err.values()) < 1e-2:
                break
        pos_err, rot_err = self._residuals(targets)
        unreachable = tuple(
            t.side
            for t in targets
            if pos_err[t.side] > cfg.position_tolerance or rot_err[t.side] > cfg.orientation_tolerance
        )
        q_out = self.configuration.q
        result = IKResult(
            joint_targets={j: float(q_out[self.model.jnt_qposadr[self._joint_id[j]]]) for j in active},
            position_error=pos_err,
            orientation_error=rot_err,
            iterations=iterations,
            unreachable=unreachable,
        )
        if strict and unreachable:
            side = unreachable[0]
            raise UnreachableTarget(
                self.sites[side], pos_err[side], rot_err[side],
                f"{cfg.position_tolerance * 100:.1f} cm, {cfg.orientation_tolerance} rad",
            )  # fmt: skip
        return result

    def _active_set(self, active: tuple[str, ...]) -> tuple[mink.DofFreezingTask, mink.VelocityLimit]:
        """The equality constraint freezing every DoF but ``active``'s, and their speed limit (cached)."""
        if active not in self._constraints:
            free = {int(self.model.jnt_dofadr[self._joint_id[j]]) for j in active}
            frozen = mink.DofFreezingTask(self.model, [d for d in range(self.model.nv) if d not in free])
            velocity = mink.VelocityLimit(self.model, {j: self.cfg.max_joint_speed for j in active})
            self._constraints[active] = (frozen, velocity)
        return self._constraints[active]

    def _residuals(self, targets: Sequence[PalmTarget]) -> tuple[dict[str, float], dict[str, float]]:
        pos_err: dict[str, float] = {}
        rot_err: dict[str, float] = {}
        for target in targets:
            error = self.tasks[target.side].compute_error(self.configuration)  # (6,): position, rotation
            pos_err[target.side] = float(np.linalg.norm(error[:3]))
            rot_err[target.side] = float(np.linalg.norm(error[3:])) if target.orientation else 0.0
        return pos_err, rot_err


def _has_ancestor(model: mujoco.MjModel, body: int, ancestors: set[int]) -> bool:
    while body > 0:
        if body in ancestors:
            return True
        body = model.body_parentid[body]
    return False
