"""The simulated G1 (one of our MuJoCo tasks) as a LeRobot :class:`~lerobot.robots.Robot`.

``connect`` builds the task's environment and resets it with ``config.seed``; ``send_action``
advances the physics by one control period (``1 / config.fps`` s) and returns the action applied
(clipped to the action space); ``get_observation`` returns the state after the last step.

Features (the layout of :mod:`roboassist_vla.envs.layout`, keyed by LeRobot's motor names
``<joint>.pos`` / ``<command>.vel``, so that a ``lerobot-record`` dataset has the same
``observation.state`` / ``action`` names as our scripted datasets and ``lerobot-rollout`` routes
every element to the policy):

- observation: one float per state joint (``<joint>.pos``, rad; the workflow adds ``base_x.pos``,
  ``base_y.pos`` m and ``base_yaw.pos`` rad) and one ``(height, width, 3)`` uint8 image per camera
  key (``observation.images.<camera>`` in a dataset);
- action: one float per arm joint target and hand servo target (``<joint>.pos``, rad; the workflow
  adds the base velocity ``base_vx.vel``, ``base_vy.vel`` m/s and ``base_wz.vel`` rad/s).

``send_action`` also accepts an end-effector command (:mod:`roboassist_vla.teleoperators.ee_command`,
or for both palms :mod:`roboassist_vla.teleoperators.bimanual_command`) and turns it into joint
targets with :class:`~.ee_control.EEVelocityControl`; the end-effector
teleoperators call :meth:`SimG1.joint_action` themselves so that stock ``lerobot-record`` records
joint targets (see :mod:`.connected`). The simulation needs no calibration.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np
from lerobot.lerobot_types import RobotAction, RobotObservation
from lerobot.robots.robot import Robot
from lerobot.utils.decorators import check_if_already_connected, check_if_not_connected

from roboassist_vla.envs.base import RoboAssistEnv
from roboassist_vla.envs.registration import gym_id, register_envs
from roboassist_vla.robots.exceptions import RobotConfigError
from roboassist_vla.robots.sim_g1 import connected
from roboassist_vla.robots.sim_g1.configuration_sim_g1 import ROBOT_TYPE, SimG1Config
from roboassist_vla.robots.sim_g1.ee_control import ARM_DOF, SIDE_DOF, EEVelocityControl
from roboassist_vla.robots.sim_g1.viewer import open_passive_viewer
from roboassist_vla.teleoperators.bimanual_command import BimanualEECommand, is_bimanual_command
from roboassist_vla.teleoperators.ee_command import EECommand, is_ee_command

logger = logging.getLogger(__name__)


class SimG1(Robot):
    """The G1 of one operating-room task, stepped in MuJoCo (see the module docstring)."""

    config_class = SimG1Config
    name = ROBOT_TYPE

    def __init__(self, config: SimG1Config) -> None:
        super().__init__(config)
        self.config = config
        self.layout = config.layout
        self.cameras = config.camera_keys  # LeRobot's record script sizes its image writers by this
        self.env: RoboAssistEnv | None = None
        self.ee_control: EEVelocityControl | None = None
        self.last_info: dict[str, Any] = {}
        self._obs: dict[str, Any] = {}
        self._viewer: Any | None = None

    # ------------------------------------------------------------------------------ features
    @property
    def observation_features(self) -> dict[str, type | tuple[int, int, int]]:
        shape = (self.config.height, self.config.width, 3)
        return {**dict.fromkeys(self.layout.state_features(), float), **dict.fromkeys(self.cameras, shape)}

    @property
    def action_features(self) -> dict[str, type]:
        return dict.fromkeys(self.layout.action_features(), float)

    # ---------------------------------------------------------------------------- connection
    @property
    def is_connected(self) -> bool:
        return self.env is not None

    @check_if_already_connected
    def connect(self, calibrate: bool = True) -> None:
        del calibrate  # nothing to calibrate in simulation
        cfg = self.config
        register_envs()
        task_kwargs = {"base": cfg.workflow_base} if self.layout.base else {}
        env = gym.make(
            gym_id(cfg.task),
            obs_type="pixels_agent_pos" if self.cameras else "state",
            cameras=self.cameras or ("global",),
            observation_width=cfg.width,
            observation_height=cfg.height,
            arms=cfg.arms,
            fps=cfg.fps,
            **task_kwargs,
        ).unwrapped
        assert isinstance(env, RoboAssistEnv)
        self.env = env
        self.ee_control = EEVelocityControl(
            env, cfg.max_linear_speed, cfg.max_angular_speed, cfg.max_lead, cfg.hand_preset
        )
        self.reset(cfg.seed)
        if cfg.viewer:
            self._viewer = open_passive_viewer(env.model, env.data)
        connected.register(self)
        logger.info("%s connected: task %s, seed %d", self, cfg.task, cfg.seed)

    @check_if_not_connected
    def reset(self, seed: int | None = None) -> None:
        """Start a new episode of the task (``seed``: the scene; None: the config's seed)."""
        assert self.env is not None and self.ee_control is not None
        self._obs, self.last_info = self.env.reset(seed=self.config.seed if seed is None else seed)
        self.ee_control.reset(self.holding_action())

    @property
    def is_calibrated(self) -> bool:
        return True

    def calibrate(self) -> None:
        """Nothing to calibrate in simulation."""

    def configure(self) -> None:
        """Nothing to configure: the config is applied at ``connect``."""

    @check_if_not_connected
    def disconnect(self) -> None:
        connected.unregister(self)
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None
        assert self.env is not None
        self.env.close()
        self.env = None
        self.ee_control = None

    # ------------------------------------------------------------------------------ control
    @check_if_not_connected
    def get_observation(self) -> RobotObservation:
        names, state = self.layout.state_features(), self._obs["agent_pos"]
        obs: dict[str, Any] = {name: float(v) for name, v in zip(names, state, strict=True)}
        for cam in self.cameras:
            obs[cam] = self._obs["pixels"][cam]
        return obs

    @check_if_not_connected
    def send_action(self, action: RobotAction) -> RobotAction:
        """Step the simulation with joint targets (every ``action_features`` key) or an end-effector
        command; returns the joint targets applied (clipped to the action space)."""
        assert self.env is not None
        if is_bimanual_command(action):  # before is_ee_command: both share the base keys
            vector = self._ee_vector(BimanualEECommand.from_action(action))
        elif is_ee_command(action):
            vector = self._ee_vector(EECommand.from_action(action))
        else:
            vector = self._joint_vector(action)
        space = self.env.action_space
        vector = np.clip(vector, space.low, space.high)
        self._obs, _, _, _, self.last_info = self.env.step(vector)
        if self._viewer is not None and self._viewer.is_running():
            self._viewer.sync()
        return self._as_action(vector)

    @check_if_not_connected
    def joint_action(self, command: EECommand | BimanualEECommand) -> RobotAction:
        """The joint targets for ``command`` (advances the end-effector goals one control period)."""
        return self._as_action(self._ee_vector(command))

    def holding_action(self) -> np.ndarray:
        """The action that holds the current arm pose with the hands open and the base still."""
        assert self.env is not None
        state = np.asarray(self._obs["agent_pos"], dtype=np.float32)
        action = np.zeros(self.layout.action_dim, dtype=np.float32)
        for i in range(len(self.layout.sides)):
            arm = slice(SIDE_DOF * i, SIDE_DOF * i + ARM_DOF)
            action[arm] = state[arm]
        return action

    def palm_position(self) -> np.ndarray:
        """The primary palm site's measured position in the robot frame, m."""
        assert self.ee_control is not None
        return self.ee_control.palm_position()

    # ---------------------------------------------------------------------------- conversions
    def _ee_vector(self, command: EECommand | BimanualEECommand) -> np.ndarray:
        assert self.ee_control is not None and self.env is not None
        space = self.env.action_space
        return np.clip(self.ee_control(command), space.low, space.high)

    def _joint_vector(self, action: Mapping[str, Any]) -> np.ndarray:
        names = self.layout.action_features()
        missing = [n for n in names if n not in action]
        if missing:
            raise RobotConfigError(f"action[{missing[0]!r}]", None, "a joint target (float, rad)")
        vector = np.array([float(action[n]) for n in names], dtype=np.float32)
        control = self.ee_control
        if control is not None and not np.array_equal(vector, control.action):
            control.reset(vector)  # targets from elsewhere (replay, policy): later commands start here
        return vector

    def _as_action(self, vector: np.ndarray) -> dict[str, float]:
        return {name: float(v) for name, v in zip(self.layout.action_features(), vector, strict=True)}
