"""Which scripted expert grasps each object class in :class:`~roboassist_vla.envs.tasks.GraspEnv`.

Most classes are grasped by :class:`~roboassist_vla.data.experts.grasp.GraspExpert` with their
:data:`~roboassist_vla.grasping.styles.GRASP_STYLES` entry; a class whose shape needs a different
script (another phase sequence, both hands) names its expert class in :data:`GRASP_EXPERT_CLASSES`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from roboassist_vla.data.experts.base import ScriptedExpert
from roboassist_vla.data.experts.bimanual_grasp import BimanualGraspExpert
from roboassist_vla.data.experts.edge_grasp import EdgeGraspExpert
from roboassist_vla.data.experts.grasp import GraspExpert
from roboassist_vla.grasping.styles import GRASP_STYLES
from roboassist_vla.sim.scene.objects import OBJECT_CLASS_NAMES

if TYPE_CHECKING:
    from roboassist_vla.envs.tasks import GraspEnv

GRASP_EXPERT_CLASSES: dict[str, type[ScriptedExpert]] = {
    # Flat boxes: dragged to the table edge until they overhang, then pinched (edge_grasp.py).
    "gauze": EdgeGraspExpert,
    # Carried with two hands (bimanual_grasp.py): one under each end handle, a palm on each end face.
    "surgical_drape": BimanualGraspExpert,
    "aluminum_box": BimanualGraspExpert,
}
"""Object class name -> the expert class that grasps it (classes not listed: :class:`GraspExpert`)."""
assert set(GRASP_EXPERT_CLASSES) | set(GRASP_STYLES) == set(OBJECT_CLASS_NAMES), "a class nobody grasps"


def grasp_expert(env: GraspEnv) -> ScriptedExpert:
    """The scripted grasp expert for ``env.target``, bound to ``env``."""
    return GRASP_EXPERT_CLASSES.get(env.target, GraspExpert)(env)  # type: ignore[call-arg]
