"""LeRobot registration: ``--env.type=roboassist --env.task=<task>``.

Reachable from stock ``lerobot-eval`` / ``lerobot-train`` with
``--env.discover_packages_path=roboassist_vla.envs`` (lerobot imports the package and all its
submodules, which registers both this config and the gym ids). Tasks: ``grasp_<object class>`` for
the seven classes, ``place``, ``handover``, ``workflow``. Follows lerobot 0.6.1's MuJoCo benchmark
configs (``RoboCasaEnv``): the env emits ``pixels/<camera>`` and ``agent_pos``; ``features_map``
renames them to ``observation.images.<camera>`` and ``observation.state``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from lerobot.configs import FeatureType, PolicyFeature
from lerobot.envs.configs import EnvConfig
from lerobot.utils.constants import ACTION, OBS_IMAGES, OBS_STATE

from roboassist_vla.envs.layout import ActionLayout
from roboassist_vla.envs.registration import EPISODE_STEPS, NAMESPACE, TASKS, register_envs, task_arms
from roboassist_vla.sim.exceptions import ConfigError


@EnvConfig.register_subclass("roboassist")
@dataclass
class RoboAssistEnvConfig(EnvConfig):
    """The operating-room tasks as a LeRobot env.

    Attributes:
        task: a task of :data:`roboassist_vla.envs.registration.TASKS`.
        fps: control rate, Hz.
        episode_length: steps per episode (None: the task's default).
        obs_type: ``pixels_agent_pos`` or ``state``.
        camera_name: comma-separated camera keys (``global``, ``head``, ``wrist``, ...).
        observation_height, observation_width: training resolution, pixels.
        arms: ``right``, ``left`` or ``both`` (sets the action/state size); unset: the task's own
            (:func:`~roboassist_vla.envs.registration.task_arms`: both for ``grasp_aluminum_box``).
    """

    task: str = "grasp_bottle"
    fps: int = 30
    episode_length: int | None = None
    obs_type: str = "pixels_agent_pos"
    render_mode: str = "rgb_array"
    camera_name: str = "global,head,wrist"
    observation_height: int = 96
    observation_width: int = 96
    visualization_height: int = 240
    visualization_width: int = 320
    arms: str | None = None
    features: dict[str, PolicyFeature] = field(default_factory=dict)
    features_map: dict[str, str] = field(default_factory=lambda: {ACTION: ACTION, "agent_pos": OBS_STATE})

    def __post_init__(self) -> None:
        if self.task not in TASKS:
            raise ConfigError("env.task", self.task, f"one of {list(TASKS)}")
        if self.arms is None:
            self.arms = task_arms(self.task)
        layout = ActionLayout(self.arms, base=self.task == "workflow")  # type: ignore[arg-type]
        self.features[ACTION] = PolicyFeature(type=FeatureType.ACTION, shape=(layout.action_dim,))
        self.features["agent_pos"] = PolicyFeature(type=FeatureType.STATE, shape=(layout.state_dim,))
        if self.obs_type == "pixels_agent_pos":
            for cam in self.cameras:
                self.features[f"pixels/{cam}"] = PolicyFeature(
                    type=FeatureType.VISUAL, shape=(self.observation_height, self.observation_width, 3)
                )
                self.features_map[f"pixels/{cam}"] = f"{OBS_IMAGES}.{cam}"
        elif self.obs_type != "state":
            raise ConfigError("env.obs_type", self.obs_type, "'pixels_agent_pos' or 'state'")

    @property
    def cameras(self) -> tuple[str, ...]:
        return tuple(c.strip() for c in self.camera_name.split(",") if c.strip())

    @property
    def package_name(self) -> str:
        return NAMESPACE

    @property
    def gym_kwargs(self) -> dict[str, Any]:
        return {
            "obs_type": self.obs_type,
            "render_mode": self.render_mode,
            "cameras": self.cameras,
            "observation_height": self.observation_height,
            "observation_width": self.observation_width,
            "visualization_height": self.visualization_height,
            "visualization_width": self.visualization_width,
            "arms": self.arms,
            "fps": self.fps,
            "max_episode_steps": self.episode_length or EPISODE_STEPS[self.task.split("_")[0]],
        }

    def create_envs(self, n_envs: int, use_async_envs: bool = False):
        register_envs()  # the gym ids live in this package, not in a ``gym_roboassist`` package
        return super().create_envs(n_envs=n_envs, use_async_envs=use_async_envs)
