"""LeRobot plugin shim: importing it registers ``--env.type=roboassist`` and the ``gym_roboassist/*`` ids."""

from roboassist_vla.envs.configs import RoboAssistEnvConfig
from roboassist_vla.envs.registration import register_envs

register_envs()

__all__ = ["RoboAssistEnvConfig"]
