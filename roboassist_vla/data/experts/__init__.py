"""Scripted experts: seeded, privileged-state controllers that drive the task environments through
their own action spaces (joint targets from IK, hand servo targets) to produce demonstrations."""

from roboassist_vla.data.experts.base import Phase, ScriptedExpert
from roboassist_vla.data.experts.grasp import (
    GRASP_STYLES,
    EpisodeResult,
    GraspExpert,
    GraspStyle,
    run_episode,
)

__all__ = [
    "GRASP_STYLES",
    "EpisodeResult",
    "GraspExpert",
    "GraspStyle",
    "Phase",
    "ScriptedExpert",
    "run_episode",
]
