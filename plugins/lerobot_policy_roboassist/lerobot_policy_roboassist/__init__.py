"""LeRobot plugin shim: importing it registers ``--policy.type=roboassist_expert``."""

from roboassist_vla.policies import RoboAssistExpertConfig

__all__ = ["RoboAssistExpertConfig"]
