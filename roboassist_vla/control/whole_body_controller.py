"""One control tick of the whole G1: the single place where commands become ``data.ctrl``.

Split of authority (the GR00T-style decoupled whole-body controller): the legs always follow the RL
locomotion policy; the waist and arm joints follow the policy unless a manipulation target overrides
them, joint by joint; the hands' position servos follow hand targets. The policy was trained with
its own arms (holosoma: no residual upper body), so by default it is shown the overridden joints at
its own targets and at rest (``mask_overridden_joints``): the held arm then acts on it only through
the dynamics. Measured (bench/control.py): unmasked, poses with straight arms raised forward make it
fall; masked, nothing in the sweep fell, but arms far forward make the base creep forward. Overridden
joints get the policy's PD gains plus MuJoCo's bias torque (gravity + Coriolis) as feedforward, so the
soft arm gains (kp ~ 14 N m/rad) hold IK targets without ~0.3 rad of sag.

Every base velocity command goes through one hook, ``v_cmd = regulate(v_nom, state)``, before the
policy sees it, so the safety layer's scaling plugs in without touching navigation or teleop code.

Timing: one :meth:`WholeBodyController.step` is one 50 Hz policy tick = ``decimation`` physics steps
(10 at 2 ms), with the joint PD recomputed at every physics step.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Literal, Protocol, get_args

import mujoco
import numpy as np

from roboassist_vla.control.exceptions import ControlConfigError
from roboassist_vla.control.hand_servos import HandServos
from roboassist_vla.control.joint_pd import PDGains
from roboassist_vla.control.locomotion_policy import (
    STAND_STILL,
    LocomotionConfig,
    LocomotionPolicy,
    VelocityCommand,
)
from roboassist_vla.sim.robot import G1_BODY_JOINTS, LEFT_ARM_JOINTS, RIGHT_ARM_JOINTS, WAIST_JOINTS, G1Model

UPPER_BODY_JOINTS: tuple[str, ...] = (*WAIST_JOINTS, *LEFT_ARM_JOINTS, *RIGHT_ARM_JOINTS)
BaseMode = Literal["policy", "kinematic"]


@dataclass(frozen=True)
class BaseState:
    """Planar state of the pelvis: world pose (m, rad) and heading-frame velocity (m/s, rad/s)."""

    x: float
    y: float
    yaw: float
    vx: float
    vy: float
    yaw_rate: float
    time: float


class VelocityRegulator(Protocol):
    """``v_cmd = regulate(v_nom, state)``: the safety layer's hook on every base velocity command."""

    def __call__(self, v_nom: VelocityCommand, state: BaseState) -> VelocityCommand: ...


def pass_through(v_nom: VelocityCommand, state: BaseState) -> VelocityCommand:
    """The identity regulator (no safety layer attached)."""
    del state
    return v_nom


@dataclass(frozen=True)
class WholeBodyCommand:
    """What the robot should do during the next tick.

    Attributes:
        base_velocity: nominal base velocity (before the regulator).
        joint_targets: waist/arm joint name -> target angle (rad); these joints leave the policy.
        hand_targets: hand actuator name -> servo target (rad); hands not named keep their last target.
    """

    base_velocity: VelocityCommand = STAND_STILL
    joint_targets: Mapping[str, float] = field(default_factory=dict)
    hand_targets: Mapping[str, float] = field(default_factory=dict)


@dataclass
class WholeBodyConfig:
    """Locomotion policy settings and how overridden upper-body joints are tracked.

    Attributes:
        base_mode: ``"policy"`` (default: the RL policy balances and walks the robot) or
            ``"kinematic"``: the pelvis is moved along the commanded planar velocity at its standing
            height and the legs are held in the default pose, with no balance and no policy. For fast
            data collection and tests only, never for deployment or evaluation.
        locomotion: the policy's configuration.
        upper_body_gains: floor gains of overridden joints, per joint group: each overridden joint
            gets the larger kp and the larger kd of these and the policy's trained ones; ``None``: the
            trained gains (kp ~14 N m/rad on the arms). The workflow env gives the per-skill tasks'
            arm gains (:class:`~roboassist_vla.control.joint_pd.PDGains`, kp 60 on shoulders and
            elbow): the experts were made on those, and at the trained gains the same joint targets
            track 2-4x looser (measured: the gauze rake's hook rode 0.7 cm higher, over the gauze).
            Damping is never lowered: the per-skill wrists' kd 0.5 (tuned at gravity-compensated
            2 ms physics without a balancing base) let the wrist ring past L3's joint-speed limit.
        gravity_feedforward: add the joints' bias torque (gravity + Coriolis, from MuJoCo) to the PD of
            overridden joints, so arm targets are held without sag at the policy's soft gains.
        mask_overridden_joints: show the policy overridden joints at its own targets (see
            :meth:`LocomotionPolicy.observation`) rather than where the manipulation holds them.
        check_fall: raise :class:`~roboassist_vla.control.exceptions.RobotFell` after a tick that ends fallen.
    """

    base_mode: BaseMode = "policy"
    locomotion: LocomotionConfig = field(default_factory=LocomotionConfig)
    upper_body_gains: PDGains | None = None
    gravity_feedforward: bool = True
    check_fall: bool = True
    mask_overridden_joints: bool = True

    def __post_init__(self) -> None:
        if self.base_mode not in get_args(BaseMode):
            raise ControlConfigError("whole_body.base_mode", self.base_mode, f"one of {get_args(BaseMode)}")


@dataclass(frozen=True)
class TickReport:
    """What one tick applied: the regulated command and the body joint targets (29,), rad."""

    command: VelocityCommand
    q_target: np.ndarray


class WholeBodyController:
    """Legs from the RL policy, upper body from manipulation targets, hands from hand targets."""

    def __init__(
        self,
        model: mujoco.MjModel,
        robot: G1Model,
        cfg: WholeBodyConfig | None = None,
        regulate: VelocityRegulator = pass_through,
    ) -> None:
        self.cfg = cfg or WholeBodyConfig()
        self.model = model
        self.robot = robot
        self.regulate = regulate
        self.policy = LocomotionPolicy(model, self.cfg.locomotion)
        gains = self.cfg.upper_body_gains
        self._upper_gains = None
        if gains is not None:
            table = np.array([gains.for_joint(j) for j in G1_BODY_JOINTS])
            self._upper_gains = (
                np.maximum(table[:, 0], self.policy.kp),
                np.maximum(table[:, 1], self.policy.kd),
            )
        self._joint_slot = {name: i for i, name in enumerate(G1_BODY_JOINTS)}
        self._upper = frozenset(UPPER_BODY_JOINTS)
        self.hands = HandServos(model, robot.hand_actuators)
        self._kinematic_base = np.zeros(4)  # x, y, z, yaw of the pelvis in kinematic-base mode

    def reset(self, data: mujoco.MjData, seed: int | None = None, joint_noise: float = 0.02) -> None:
        """Default standing pose on the floor, hands at their servo zero (open), policy state cleared.

        With a ``seed``, the 29 body joints start perturbed by uniform noise of +-``joint_noise`` rad
        (the same seed gives the same start, hence the same trajectory).
        """
        self.policy.place_standing(data)
        if seed is not None:
            rng = np.random.default_rng(seed)
            data.qpos[self.policy.qpos_idx] += rng.uniform(-joint_noise, joint_noise, len(G1_BODY_JOINTS))
        self.hands.open(data)
        mujoco.mj_forward(self.model, data)
        state = self.base_state(data)
        self._kinematic_base[:] = (state.x, state.y, data.qpos[self.policy.base_qpos + 2], state.yaw)

    def base_state(self, data: mujoco.MjData) -> BaseState:
        p = self.policy
        qw, qx, qy, qz = data.qpos[p.base_qpos + 3 : p.base_qpos + 7]
        yaw = math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
        vw = data.qvel[p.base_dof : p.base_dof + 3]  # free-joint linear velocity is in the world frame
        c, s = math.cos(yaw), math.sin(yaw)
        return BaseState(
            x=float(data.qpos[p.base_qpos]), y=float(data.qpos[p.base_qpos + 1]), yaw=yaw,
            vx=c * vw[0] + s * vw[1], vy=-s * vw[0] + c * vw[1],
            yaw_rate=float(data.qvel[p.base_dof + 5]), time=float(data.time),
        )  # fmt: skip

    def _override(self, joint_targets: Mapping[str, float]) -> np.ndarray:
        """Indices (into the 29 body joints) and values of the overridden joints."""
        bad = [j for j in joint_targets if j not in self._upper]
        if bad:
            raise ControlConfigError("joint_targets", bad, f"waist/arm joints of {UPPER_BODY_JOINTS}")
        return np.array([self._joint_slot[j] for j in joint_targets], dtype=int)

    def step(self, data: mujoco.MjData, command: WholeBodyCommand) -> TickReport:
        """Run one policy tick (``decimation`` physics steps) and return what was applied.

        Raises:
            RobotFell: the tick ended with the robot fallen (when ``check_fall``).
            ControlConfigError: a joint or hand target names something that is not ours to command.
        """
        policy = self.policy
        v_cmd = policy.clip_command(self.regulate(command.base_velocity, self.base_state(data)))
        slots = self._override(command.joint_targets)
        kinematic = self.cfg.base_mode == "kinematic"
        if kinematic:
            q_target = policy.default_q.copy()
        else:
            q_target = policy.act(data, v_cmd, slots if self.cfg.mask_overridden_joints else None).copy()
        q_target[slots] = np.fromiter(command.joint_targets.values(), dtype=float, count=len(slots))
        self.hands.apply(data, command.hand_targets)

        kp, kd = policy.kp.copy(), policy.kd.copy()
        if self._upper_gains is not None:
            kp[slots], kd[slots] = self._upper_gains[0][slots], self._upper_gains[1][slots]
        feedforward = np.zeros(len(G1_BODY_JOINTS))
        dof_slots = policy.dof_idx[slots]
        use_feedforward = self.cfg.gravity_feedforward and len(slots) > 0
        for _ in range(policy.decimation):
            if use_feedforward:
                # qfrc_bias is from the forward pass of the previous step: one 2 ms step stale.
                feedforward[slots] = data.qfrc_bias[dof_slots]
            data.ctrl[policy.actuator_idx] = policy.pd_torques(data, q_target, (kp, kd), feedforward)
            if kinematic:
                self._drive_base(data, v_cmd)
            mujoco.mj_step(self.model, data)
        if kinematic:
            self._drive_base(data, v_cmd, advance=False)
            mujoco.mj_forward(self.model, data)
        elif self.cfg.check_fall:
            policy.check_upright(data)
        return TickReport(command=v_cmd, q_target=q_target)

    def _drive_base(self, data: mujoco.MjData, v_cmd: VelocityCommand, advance: bool = True) -> None:
        """Kinematic-base mode: write the pelvis pose integrated from the command, and its velocity."""
        x, y, z, yaw = self._kinematic_base
        c, s = math.cos(yaw), math.sin(yaw)
        vx, vy = c * v_cmd.vx - s * v_cmd.vy, s * v_cmd.vx + c * v_cmd.vy
        if advance:
            dt = self.model.opt.timestep
            x, y, yaw = x + vx * dt, y + vy * dt, yaw + v_cmd.yaw_rate * dt
            self._kinematic_base[:] = (x, y, z, yaw)
        p = self.policy
        data.qpos[p.base_qpos : p.base_qpos + 7] = (x, y, z, math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))
        data.qvel[p.base_dof : p.base_dof + 6] = (vx, vy, 0.0, 0.0, 0.0, v_cmd.yaw_rate)
