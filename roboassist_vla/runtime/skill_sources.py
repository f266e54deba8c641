"""Where the manipulation skills take their controllers from: a small registry of sources.

A source is a name and a factory ``(skill, object_class, view) -> ExpertPolicy``: ``skill`` is
``"grasp"``, ``"place"`` or ``"handover"``, ``object_class`` the object's class name and ``view``
the :class:`~roboassist_vla.runtime.expert_view.ExpertView` of the workflow env the policy drives.
The policy has the scripted experts' interface: ``reset(seed)``, ``act(obs, info) -> np.ndarray``
(the per-skill action layout of :mod:`roboassist_vla.envs.layout`) and a ``done`` property.

``scripted`` (the experts of :mod:`roboassist_vla.data.experts`) and ``learned`` (the shipped action
experts, :mod:`roboassist_vla.runtime.learned_source`) are registered here; another source registers
itself with :func:`register_source`, so ``--skills.source=<name>`` switches the deployment to it
without changes to the runtime.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol

import numpy as np

from roboassist_vla.data.experts.bimanual_place import BimanualPlaceExpert
from roboassist_vla.data.experts.grasp import GraspExpert
from roboassist_vla.data.experts.grasp_experts import GRASP_EXPERT_CLASSES
from roboassist_vla.data.experts.handover import HandoverExpert
from roboassist_vla.data.experts.place import PlaceExpert
from roboassist_vla.runtime.expert_view import ExpertView
from roboassist_vla.sim.exceptions import ConfigError

MANIPULATION_SKILLS = ("grasp", "place", "handover")
# The hands a one-hand expert drives (every source's experts were made for the right arm); the
# planner is given only these, so that it never plans a task no skill can run.
EXPERT_HANDS = ("right",)


class ExpertPolicy(Protocol):
    """What a manipulation skill runs (the scripted experts' interface)."""

    def reset(self, seed: int | None = None) -> None: ...

    def act(self, obs: dict[str, Any], info: dict[str, Any]) -> np.ndarray: ...

    @property
    def done(self) -> bool: ...


SourceFactory = Callable[[str, str, ExpertView], ExpertPolicy]
_SOURCES: dict[str, SourceFactory] = {}


def register_source(name: str, factory: SourceFactory) -> None:
    """Make ``--skills.source=<name>`` build policies with ``factory`` (a later registration wins)."""
    _SOURCES[name] = factory


def registered_sources() -> tuple[str, ...]:
    return tuple(_SOURCES)


def check_source(name: str) -> None:
    """Raises ConfigError (one line naming ``skills.source``) unless ``name`` is registered."""
    if name not in _SOURCES:
        hint = (
            "nothing registered it: a learned source registers with "
            "roboassist_vla.runtime.skill_sources.register_source('learned', factory)"
            if name == "learned"
            else f"one of {list(_SOURCES)}"
        )
        raise ConfigError("skills.source", name, hint)


def make_policy(source: str, skill: str, object_class: str, view: ExpertView) -> ExpertPolicy:
    """The policy of ``source`` for ``skill`` on ``object_class`` in ``view``."""
    check_source(source)
    if skill not in MANIPULATION_SKILLS:
        raise ConfigError("skill", skill, f"one of {list(MANIPULATION_SKILLS)}")
    return _SOURCES[source](skill, object_class, view)


def scripted_policy(skill: str, object_class: str, view: ExpertView) -> ExpertPolicy:
    """The scripted expert of ``skill`` for ``object_class``, bound to ``view``."""
    if skill == "grasp":
        return GRASP_EXPERT_CLASSES.get(object_class, GraspExpert)(view)  # type: ignore[arg-type]
    if skill == "place":
        return (BimanualPlaceExpert if view.two_hand else PlaceExpert)(view)  # type: ignore[arg-type]
    return HandoverExpert(view)  # type: ignore[arg-type]


def learned_policy(skill: str, object_class: str, view: ExpertView) -> ExpertPolicy:
    """The shipped learned expert of ``skill`` for ``object_class`` (roboassist_vla/policies/weights/)."""
    # torch and lerobot load only when a deployment asks for learned skills.
    from roboassist_vla.runtime.learned_source import learned_skill_policy

    return learned_skill_policy(skill, object_class, view)


register_source("scripted", scripted_policy)
register_source("learned", learned_policy)
