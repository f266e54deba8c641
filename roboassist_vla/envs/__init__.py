"""Gymnasium environments of the operating room (per-skill tasks and the workflow) and their
LeRobot registration (``--env.type=roboassist``). Importing this package registers the gym ids;
``roboassist_vla.envs.configs`` registers the LeRobot ``EnvConfig``."""

import roboassist_vla.sim  # noqa: F401  (chooses MUJOCO_GL before mujoco is imported)
from roboassist_vla.envs.registration import NAMESPACE, TASKS, gym_id, register_envs

register_envs()

__all__ = ["NAMESPACE", "TASKS", "gym_id", "register_envs"]
