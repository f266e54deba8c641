"""Scripted experts: seeded, privileged-state controllers that drive the task environments through
their own action spaces (joint targets from IK, hand servo targets) to produce demonstrations."""

from roboassist_vla.data.experts.base import Phase, ScriptedExpert
from roboassist_vla.data.experts.grasp import EpisodeResult, GraspExpert, run_episode
from roboassist_vla.data.experts.handover import HandoverExpert
from roboassist_vla.data.experts.held_object import HeldObjectExpert, ReleaseTiming
from roboassist_vla.data.experts.place import PlaceExpert
from roboassist_vla.data.experts.rollout import RolloutResult, run_expert_episode

__all__ = [
    "EpisodeResult",
    "GraspExpert",
    "HandoverExpert",
    "HeldObjectExpert",
    "Phase",
    "PlaceExpert",
    "ReleaseTiming",
    "RolloutResult",
    "ScriptedExpert",
    "run_episode",
    "run_expert_episode",
]
