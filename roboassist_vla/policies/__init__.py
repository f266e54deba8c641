"""Action experts as LeRobot policies.

Importing this package registers ``--policy.type=roboassist_expert`` with LeRobot's config registry
(stock ``lerobot-train`` / ``lerobot-eval`` find it through the ``lerobot_policy_roboassist``
distribution, or ``--policy.discover_packages_path=roboassist_vla.policies``).
"""

from roboassist_vla.policies.roboassist_expert.configuration_roboassist_expert import RoboAssistExpertConfig

__all__ = ["RoboAssistExpertConfig"]
