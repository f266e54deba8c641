"""Our robots as LeRobot :class:`~lerobot.robots.Robot` plugins (``sim_g1``: the simulated G1).

Stock LeRobot CLIs load them with ``--robot.discover_packages_path=roboassist_vla.robots``, which
imports this package and its subpackages (registering ``--robot.type=roboassist_sim_g1``).
"""

from roboassist_vla.robots.sim_g1 import SimG1, SimG1Config

__all__ = ["SimG1", "SimG1Config"]
