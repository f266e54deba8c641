"""RoboAssist VLA: a LeRobot-based VLA training and deployment pipeline for humanoid surgical
assistance in MuJoCo."""

__version__ = "0.1.0"
