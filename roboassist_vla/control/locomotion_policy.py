"""The RL locomotion policy of the G1: ONNX inference at 50 Hz and joint PD at every physics step.

Interface (read from the ``holosoma-inference`` wheel, see :mod:`roboassist_vla.control.locomotion_assets`):
the observation is the concatenation, in sorted term order, of

    actions (29, last raw output) | base_ang_vel (3, pelvis frame, x0.25) | command_ang_vel (1)
    | command_lin_vel (2) | cos_phase (2) | dof_pos (29, q - q_default) | dof_vel (29, x0.05)
    | projected_gravity (3, pelvis frame) | sin_phase (2)

with the scales of ``interface.json``. The gait phase of the two legs starts at (0, pi) and advances
2 pi / (rl_rate * gait_period) per tick; when |command| < 0.01 both legs sit at pi (stand still) and
the phase restarts at (0, pi) when motion resumes. The joint target is q_default + 0.25 clip(a, -100,
100), tracked by tau = kp (q* - q) - kd qd with the per-joint kp, kd of the ONNX metadata, clipped to
the actuators' ctrlrange. Commands are in the pelvis heading frame: vx forward, vy left (m/s), yaw
rate about +z (rad/s).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from typing import get_args

import mujoco
import numpy as np
import onnxruntime as ort

from roboassist_vla.control.exceptions import ControlConfigError, PolicyAssetError, RobotFell
from roboassist_vla.control.locomotion_assets import PolicyName, locate_policy
from roboassist_vla.sim.robot import FLOOR_GEOM, G1_BODY_JOINTS

# The wheel's runner compares the command norm against this to decide "stand still" (locomotion.py).
STAND_STILL_SPEED = 0.01


@dataclass(frozen=True)
class VelocityCommand:
    """Base velocity in the robot's heading frame: vx forward, vy left (m/s), yaw_rate (rad/s)."""

    vx: float = 0.0
    vy: float = 0.0
    yaw_rate: float = 0.0

    def __post_init__(self) -> None:
        for name in ("vx", "vy", "yaw_rate"):
            if not math.isfinite(getattr(self, name)):
                raise ControlConfigError(f"VelocityCommand.{name}", getattr(self, name), "a finite number")

    @property
    def is_stand_still(self) -> bool:
        return math.hypot(self.vx, self.vy) < STAND_STILL_SPEED and abs(self.yaw_rate) < STAND_STILL_SPEED

    def scaled(self, alpha: float) -> VelocityCommand:
        return VelocityCommand(self.vx * alpha, self.vy * alpha, self.yaw_rate * alpha)

    def as_array(self) -> np.ndarray:
        return np.array([self.vx, self.vy, self.yaw_rate])


STAND_STILL = VelocityCommand()


@dataclass
class LocomotionConfig:
    """Which policy, the command limits we allow, and when the robot counts as fallen.

    Attributes:
        policy: ``"fastsac"`` (the wheel's default for the G1) or ``"ppo"``.
        max_vx, max_vy, max_yaw_rate: symmetric command limits (m/s, rad/s); each must lie inside the
            range the policy was trained on (ONNX metadata ``command_ranges``). Commands are saturated.
        fall_height: pelvis height below which the robot has fallen, m (standing: ~0.75).
        fall_tilt: pelvis tilt from vertical above which it has fallen, rad.
        onnx_threads: intra-op threads of onnxruntime; 1 keeps inference deterministic and cheap.
    """

    policy: PolicyName = "fastsac"
    max_vx: float = 0.8
    max_vy: float = 0.4
    max_yaw_rate: float = 0.8
    fall_height: float = 0.45
    fall_tilt: float = 0.8
    onnx_threads: int = 1

    def __post_init__(self) -> None:
        if self.policy not in get_args(PolicyName):
            raise ControlConfigError("locomotion.policy", self.policy, f"one of {get_args(PolicyName)}")
        for name in ("max_vx", "max_vy", "max_yaw_rate", "fall_height"):
            if not getattr(self, name) > 0.0:
                raise ControlConfigError(f"locomotion.{name}", getattr(self, name), "> 0")
        if not 0.0 < self.fall_tilt < math.pi:
            raise ControlConfigError("locomotion.fall_tilt", self.fall_tilt, "in (0, pi) rad")
        if self.onnx_threads < 1:
            raise ControlConfigError("locomotion.onnx_threads", self.onnx_threads, ">= 1")


def _index_of(model: mujoco.MjModel, obj: mujoco.mjtObj, name: str) -> int:
    index = mujoco.mj_name2id(model, obj, name)
    if index < 0:
        raise ControlConfigError("model", name, f"a {obj.name.removeprefix('mjOBJ_').lower()} of the model")
    return index


def projected_gravity(quat_wxyz: np.ndarray) -> np.ndarray:
    """World gravity direction (0, 0, -1) expressed in the body frame of orientation ``quat_wxyz``."""
    rot = np.empty(9)
    mujoco.mju_quat2Mat(rot, quat_wxyz)
    return -rot.reshape(3, 3)[2]  # R^T (0, 0, -1) = -(third row of R)


class LocomotionPolicy:
    """The ONNX locomotion policy bound to a compiled G1 model (a free-base G1 of :mod:`sim.robot`).

    State (gait phase, last action) lives here; the MuJoCo state is passed in explicitly.
    """

    def __init__(self, model: mujoco.MjModel, cfg: LocomotionConfig | None = None) -> None:
        self.cfg = cfg or LocomotionConfig()
        self.model = model
        onnx_path, interface_path = locate_policy(self.cfg.policy)
        self.interface = json.loads(interface_path.read_text())
        options = ort.SessionOptions()
        options.intra_op_num_threads = self.cfg.onnx_threads
        options.inter_op_num_threads = 1
        self.session = ort.InferenceSession(str(onnx_path), options, providers=["CPUExecutionProvider"])
        meta = {k: json.loads(v) for k, v in self.session.get_modelmeta().custom_metadata_map.items()}
        for key in ("kp", "kd", "dof_names", "command_ranges"):
            if key not in meta:
                raise PolicyAssetError(onnx_path, f"ONNX metadata lacks {key!r}")
        if tuple(meta["dof_names"]) != G1_BODY_JOINTS or tuple(self.interface["dof_names"]) != G1_BODY_JOINTS:
            raise PolicyAssetError(
                onnx_path, "joint order differs from roboassist_vla.sim.robot.G1_BODY_JOINTS"
            )
        self.kp = np.asarray(meta["kp"], dtype=float)
        self.kd = np.asarray(meta["kd"], dtype=float)
        self.command_ranges: dict[str, list[float]] = meta["command_ranges"]
        self._check_limits()

        self.default_q = np.asarray(self.interface["default_dof_angles"], dtype=float)
        self.action_scale = float(self.interface["action_scale"])
        self.rl_rate = float(self.interface["rl_rate"])
        self.phase_dt = 2.0 * math.pi / (self.rl_rate * float(self.interface["gait_period"]))
        self.obs_dim = sum(self.interface["obs_dims"][t] for t in self.interface["obs_terms"])
        self._input_name = self.session.get_inputs()[0].name
        expected = self.session.get_inputs()[0].shape[-1]
        if self.interface["history_length"] != 1 or self.obs_dim != expected:
            raise PolicyAssetError(
                onnx_path, f"interface gives {self.obs_dim} inputs, the model takes {expected}"
            )

        base = _index_of(model, mujoco.mjtObj.mjOBJ_JOINT, "floating_base_joint")
        self.base_qpos = int(model.jnt_qposadr[base])
        self.base_dof = int(model.jnt_dofadr[base])
        joints = [_index_of(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in G1_BODY_JOINTS]
        self.qpos_idx = model.jnt_qposadr[joints].astype(int)
        self.dof_idx = model.jnt_dofadr[joints].astype(int)
        self.actuator_idx = np.array(
            [_index_of(model, mujoco.mjtObj.mjOBJ_ACTUATOR, j) for j in G1_BODY_JOINTS]
        )
        self.torque_low = model.actuator_ctrlrange[self.actuator_idx, 0].copy()
        self.torque_high = model.actuator_ctrlrange[self.actuator_idx, 1].copy()
        self.decimation = round(1.0 / (self.rl_rate * model.opt.timestep))
        if not math.isclose(self.decimation * model.opt.timestep * self.rl_rate, 1.0, rel_tol=1e-6):
            raise ControlConfigError(
                "model.opt.timestep", model.opt.timestep, f"a divisor of 1/{self.rl_rate} s"
            )
        self.reset()

    def _check_limits(self) -> None:
        for name, key in (("max_vx", "lin_vel_x"), ("max_vy", "lin_vel_y"), ("max_yaw_rate", "ang_vel_yaw")):
            lo, hi = self.command_ranges[key]
            if not -getattr(self.cfg, name) >= lo or not getattr(self.cfg, name) <= hi:
                raise ControlConfigError(
                    f"locomotion.{name}", getattr(self.cfg, name), f"within [{lo}, {hi}]"
                )

    # --- state -------------------------------------------------------------------------------
    def reset(self) -> None:
        """Forget the gait phase and the last action (the wheel's start-policy state)."""
        self.phase = np.array([0.0, math.pi])
        self.last_action = np.zeros(len(G1_BODY_JOINTS), dtype=np.float32)
        self.is_standing = False
        self.q_target = self.default_q.copy()

    def place_standing(self, data: mujoco.MjData) -> None:
        """Put the robot in its default standing pose with the feet on the floor, at rest.

        Resets ``data`` first and keeps the planar pose (x, y, yaw) the model was built with; the pelvis
        height is set so that the lowest collision geom of the robot touches the floor.
        """
        mujoco.mj_resetData(self.model, data)  # time, warm starts, actuator states: a repeatable start
        data.qpos[self.qpos_idx] = self.default_q
        data.qpos[self.base_qpos + 2] = 1.0
        mujoco.mj_kinematics(self.model, data)
        mujoco.mj_collision(self.model, data)
        lowest = math.inf
        floor = _index_of(self.model, mujoco.mjtObj.mjOBJ_GEOM, FLOOR_GEOM)
        for g in range(self.model.ngeom):
            if g == floor or not (self.model.geom_contype[g] or self.model.geom_conaffinity[g]):
                continue
            if self.model.body_rootid[self.model.geom_bodyid[g]] == 0:
                continue  # world geoms (tables, floor) are not part of the robot
            lowest = min(lowest, _geom_bottom(self.model, data, g))
        data.qpos[self.base_qpos + 2] -= lowest
        data.ctrl[:] = 0.0
        mujoco.mj_forward(self.model, data)
        self.reset()

    # --- 50 Hz policy ------------------------------------------------------------------------
    def clip_command(self, command: VelocityCommand) -> VelocityCommand:
        """Saturate the command to the configured limits."""
        c = self.cfg
        return VelocityCommand(
            float(np.clip(command.vx, -c.max_vx, c.max_vx)),
            float(np.clip(command.vy, -c.max_vy, c.max_vy)),
            float(np.clip(command.yaw_rate, -c.max_yaw_rate, c.max_yaw_rate)),
        )

    def _advance_phase(self, command: VelocityCommand) -> None:
        # Same arithmetic as the wheel's update_phase_time, run before the observation is built.
        self.phase = np.fmod(self.phase + self.phase_dt + math.pi, 2.0 * math.pi) - math.pi
        if command.is_stand_still:
            self.phase[:] = math.pi
            self.is_standing = True
        elif self.is_standing:
            self.phase = np.array([0.0, math.pi])
            self.is_standing = False

    def observation(
        self, data: mujoco.MjData, command: VelocityCommand, masked: np.ndarray | None = None
    ) -> np.ndarray:
        """The policy input (1, 100) for the current state, phase and (already clipped) command.

        ``masked``: indices (into the 29 body joints) the policy does not drive this tick; they are
        observed at the policy's own last target and at rest, so that an arm held elsewhere by a
        manipulation controller does not put the observation outside what the policy was trained on.
        """
        quat = data.qpos[self.base_qpos + 3 : self.base_qpos + 7]
        q, qd = data.qpos[self.qpos_idx], data.qvel[self.dof_idx]
        if masked is not None and len(masked):
            q, qd = q.copy(), qd.copy()
            q[masked], qd[masked] = self.q_target[masked], 0.0
        terms = {
            "actions": self.last_action,
            # A free joint's angular velocity is in the body (pelvis) frame, as the IMU gyro reports it.
            "base_ang_vel": data.qvel[self.base_dof + 3 : self.base_dof + 6],
            "command_ang_vel": (command.yaw_rate,),
            "command_lin_vel": (command.vx, command.vy),
            "cos_phase": np.cos(self.phase),
            "dof_pos": q - self.default_q,
            "dof_vel": qd,
            "projected_gravity": projected_gravity(quat),
            "sin_phase": np.sin(self.phase),
        }
        scales = self.interface["obs_scales"]
        parts = [np.asarray(terms[t], dtype=float) * scales[t] for t in self.interface["obs_terms"]]
        return np.concatenate(parts).astype(np.float32)[None, :]

    def infer(self, obs: np.ndarray) -> np.ndarray:
        """Raw network output (29,) for one observation (1, 100)."""
        return self.session.run(None, {self._input_name: obs})[0][0]

    def act(
        self, data: mujoco.MjData, command: VelocityCommand, masked: np.ndarray | None = None
    ) -> np.ndarray:
        """One 50 Hz policy tick: advance the phase, infer, and return the joint targets q* (29,), rad.

        ``masked``: see :meth:`observation`.
        """
        command = self.clip_command(command)
        self._advance_phase(command)
        action = np.clip(self.infer(self.observation(data, command, masked)), -100.0, 100.0)
        self.last_action = action.astype(np.float32)
        self.q_target = self.default_q + self.action_scale * action
        return self.q_target

    # --- every physics step ------------------------------------------------------------------
    def pd_torques(
        self,
        data: mujoco.MjData,
        q_target: np.ndarray,
        gains: tuple[np.ndarray, np.ndarray] | None = None,
        feedforward: np.ndarray | None = None,
    ) -> np.ndarray:
        """tau = kp (q* - q) - kd qd + feedforward, clipped to the motors' ctrlrange, N m.

        ``gains``: (kp, kd), each (29,) in N m/rad and N m s/rad; default the trained gains.
        ``feedforward`` (29,) N m.
        """
        kp, kd = (self.kp, self.kd) if gains is None else gains
        tau = kp * (q_target - data.qpos[self.qpos_idx]) - kd * data.qvel[self.dof_idx]
        if feedforward is not None:
            tau += feedforward
        return np.clip(tau, self.torque_low, self.torque_high)

    # --- safety ------------------------------------------------------------------------------
    def base_height_and_tilt(self, data: mujoco.MjData) -> tuple[float, float]:
        """Pelvis height above the floor (m) and angle of its z axis from world +z (rad)."""
        quat = data.qpos[self.base_qpos + 3 : self.base_qpos + 7]
        up_z = -projected_gravity(quat)[2]
        return float(data.qpos[self.base_qpos + 2]), math.acos(float(np.clip(up_z, -1.0, 1.0)))

    def check_upright(self, data: mujoco.MjData) -> None:
        """Raise :class:`RobotFell` when the pelvis is too low or too tilted."""
        height, tilt = self.base_height_and_tilt(data)
        if height < self.cfg.fall_height:
            raise RobotFell(data.time, height, tilt, f"base height below {self.cfg.fall_height} m")
        if tilt > self.cfg.fall_tilt:
            raise RobotFell(data.time, height, tilt, f"tilt above {self.cfg.fall_tilt} rad")


def _geom_bottom(model: mujoco.MjModel, data: mujoco.MjData, geom: int) -> float:
    """Lowest world z of a collision primitive (sphere, capsule, cylinder, box; else its bounding sphere)."""
    kind, size = model.geom_type[geom], model.geom_size[geom]
    centre, rot = data.geom_xpos[geom], data.geom_xmat[geom].reshape(3, 3)
    if kind == mujoco.mjtGeom.mjGEOM_SPHERE:
        return centre[2] - size[0]
    if kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
        return centre[2] - abs(rot[2, 2]) * size[1] - size[0]
    if kind == mujoco.mjtGeom.mjGEOM_CYLINDER:
        return centre[2] - abs(rot[2, 2]) * size[1] - math.sqrt(max(0.0, 1.0 - rot[2, 2] ** 2)) * size[0]
    if kind == mujoco.mjtGeom.mjGEOM_BOX:
        return centre[2] - float(np.abs(rot[2]) @ size)
    return centre[2] - model.geom_rbound[geom]
