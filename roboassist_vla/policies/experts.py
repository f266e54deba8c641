"""The expert catalogue: which experts exist, which dataset trains each and which env evaluates it.

The paper fine-tunes one grasp expert per object class and shared placement and handover experts.
Here an expert is named after its skill dataset: ``grasp_<class>`` (seven), ``place`` (one hand, the
five held classes), ``place_two_hand`` (drape and box, 26-dim) and ``handover``.
"""

from __future__ import annotations

from dataclasses import dataclass

from roboassist_vla.envs.layout import ActionLayout, ArmSelection
from roboassist_vla.policies.errors import PolicyConfigError
from roboassist_vla.sim.scene.objects import OBJECT_CLASS_NAMES, OBJECT_CLASSES


@dataclass(frozen=True)
class ExpertSpec:
    """One action expert.

    Attributes:
        name: the expert's name, also its conditioning id in the shared backbone.
        repo_id: the LeRobot dataset that trains it (``roboassist/<name>``).
        task: the ``--env.task`` that evaluates it.
        objects: the object classes its evaluation episodes hold or grasp.
        arms: ``right`` (13-dim actions) or ``both`` (26-dim).
    """

    name: str
    repo_id: str
    task: str
    objects: tuple[str, ...]
    arms: ArmSelection

    @property
    def action_dim(self) -> int:
        return ActionLayout(self.arms).action_dim


def _catalogue() -> dict[str, ExpertSpec]:
    one_hand = tuple(n for n in OBJECT_CLASS_NAMES if OBJECT_CLASSES[n].hands == 1)
    two_hand = tuple(n for n in OBJECT_CLASS_NAMES if OBJECT_CLASSES[n].hands == 2)
    specs = [
        ExpertSpec(
            f"grasp_{n}",
            f"roboassist/grasp_{n}",
            f"grasp_{n}",
            (n,),
            "both" if OBJECT_CLASSES[n].hands == 2 else "right",
        )
        for n in OBJECT_CLASS_NAMES
    ]
    specs += [
        ExpertSpec("place", "roboassist/place", "place", one_hand, "right"),
        ExpertSpec("place_two_hand", "roboassist/place_two_hand", "place", two_hand, "both"),
        ExpertSpec("handover", "roboassist/handover", "handover", one_hand, "right"),
    ]
    return {s.name: s for s in specs}


EXPERTS: dict[str, ExpertSpec] = _catalogue()
EXPERT_NAMES: tuple[str, ...] = tuple(EXPERTS)


def expert_spec(name: str) -> ExpertSpec:
    """The spec of expert ``name``; a one-line error naming it when unknown."""
    if name not in EXPERTS:
        raise PolicyConfigError("expert", name, f"one of {list(EXPERTS)}")
    return EXPERTS[name]
