"""The simulated G1 as a LeRobot robot: ``--robot.type=roboassist_sim_g1``.

Importing this package registers the config with LeRobot; stock CLIs find it with
``--robot.discover_packages_path=roboassist_vla.robots``.
"""

from roboassist_vla.robots.sim_g1.configuration_sim_g1 import ROBOT_TYPE, SimG1Config
from roboassist_vla.robots.sim_g1.sim_g1 import SimG1

__all__ = ["ROBOT_TYPE", "SimG1", "SimG1Config"]
