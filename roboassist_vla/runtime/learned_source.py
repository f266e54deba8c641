"""``--skills.source=learned``: the shipped action experts as the manipulation skills' policies.

The experts were trained on the per-skill envs' observations (``global``, ``head`` and the primary
arm's ``wrist`` camera at their training size, the skill's arm and hand joints). The deployment env
renders no frames for its skills, so :class:`LearnedSkillPolicy` renders the cameras an expert reads
from the deployment's own simulation state each control step and hands them, with the view's state,
to :class:`~roboassist_vla.policies.expert_skill.LearnedExpert`. Which expert: ``grasp_<class>``,
``place`` (``place_two_hand`` for a two-hand class) or ``handover``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from roboassist_vla.policies.errors import PolicyConfigError
from roboassist_vla.policies.expert_skill import WEIGHTS_DIR, LearnedExpert, shipped_checkpoint
from roboassist_vla.runtime.expert_view import ExpertView
from roboassist_vla.sim.cameras import camera_for_key
from roboassist_vla.sim.rendering import CameraRenderer, RenderConfig


def expert_name(skill: str, object_class: str, two_hand: bool) -> str:
    """The expert of the catalogue that performs ``skill`` on ``object_class``."""
    if skill == "grasp":
        return f"grasp_{object_class}"
    return "place_two_hand" if skill == "place" and two_hand else skill


class LearnedSkillPolicy:
    """A learned expert driving a skill in the deployment world (the scripted experts' interface)."""

    def __init__(self, expert: LearnedExpert, view: ExpertView) -> None:
        self.expert, self.view = expert, view
        size = expert.config.image_features[expert.config.camera_keys[0]].shape[-1]
        self._renderer = CameraRenderer(view.env.model, RenderConfig(width=size, height=size))
        side = view.layout.primary_side
        self._cameras = {c: camera_for_key(c, side) for c in expert.cameras}
        self.phase = "policy"

    @property
    def done(self) -> bool:
        return self.expert.done

    def reset(self, seed: int | None = None) -> None:
        self.expert.reset(seed)

    def act(self, obs: dict[str, Any], info: dict[str, Any]) -> np.ndarray:
        data = self.view.env.data
        pixels = {key: self._renderer.rgb(data, camera) for key, camera in self._cameras.items()}
        return self.expert.act({"pixels": pixels, "agent_pos": np.asarray(obs["agent_pos"])}, info)

    def close(self) -> None:
        self._renderer.close()


def learned_skill_policy(
    skill: str, object_class: str, view: ExpertView, root: Path = WEIGHTS_DIR
) -> LearnedSkillPolicy:
    """The shipped expert for ``skill`` on ``object_class``; a one-line error when none was shipped."""
    name = expert_name(skill, object_class, view.two_hand)
    checkpoint = shipped_checkpoint(name, root)
    if checkpoint is None:
        raise PolicyConfigError("skills.source", "learned", f"a shipped checkpoint {root / name}/")
    return LearnedSkillPolicy(LearnedExpert(checkpoint), view)
