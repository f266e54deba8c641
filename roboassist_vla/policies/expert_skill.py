"""A trained expert as a skill: the scripted experts' interface over a LeRobot checkpoint.

``LearnedExpert(checkpoint).act(obs, info)`` takes the env's raw observation (``pixels`` per
camera, ``agent_pos``), runs LeRobot's pre-processor, the policy's ``select_action`` (a chunk every
``n_action_steps`` steps, or temporal ensembling) and the post-processor, and returns the action in
the per-skill layout (envs/layout.py). It never reads privileged state: ``info`` is ignored.

The shipped checkpoints live in ``roboassist_vla/policies/weights/<expert>/`` (made by ``train.py``,
each with its model card); :func:`shipped_checkpoint` finds one.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import torch
from lerobot.configs import PreTrainedConfig
from lerobot.envs.utils import preprocess_observation
from lerobot.policies.factory import make_pre_post_processors
from safetensors import SafetensorError

from roboassist_vla.policies.errors import CheckpointError, PolicyError
from roboassist_vla.policies.roboassist_expert.modeling_roboassist_expert import RoboAssistExpertPolicy

WEIGHTS_DIR = Path(__file__).resolve().parent / "weights"
CHECKPOINT_FILES = (
    "config.json",
    "model.safetensors",
    "policy_preprocessor.json",
    "policy_postprocessor.json",
)


def shipped_checkpoint(expert: str, root: Path = WEIGHTS_DIR) -> Path | None:
    """The folder of ``expert``'s checkpoint under ``root``, or None when none was shipped."""
    path = root / expert
    return path if (path / "config.json").exists() else None


def _check_files(checkpoint: Path) -> None:
    for name in CHECKPOINT_FILES:
        if not (checkpoint / name).is_file():
            raise CheckpointError(checkpoint / name, "missing")


class LearnedExpert:
    """A LeRobot policy checkpoint with the scripted experts' interface (``ScriptedExpert``).

    Raises:
        CheckpointError: a checkpoint file is missing, unreadable or does not match the policy.
    """

    def __init__(self, checkpoint: Path | str, device: str = "cpu") -> None:
        self.checkpoint = Path(checkpoint)
        _check_files(self.checkpoint)
        try:
            cfg = PreTrainedConfig.from_pretrained(self.checkpoint)
        except (json.JSONDecodeError, OSError, TypeError, ValueError) as e:
            raise CheckpointError(
                self.checkpoint / "config.json", f"unreadable ({type(e).__name__})"
            ) from None
        cfg.device = device
        try:
            self.policy = RoboAssistExpertPolicy.from_pretrained(self.checkpoint, config=cfg, strict=True)
        except (SafetensorError, RuntimeError, OSError) as e:
            reason = str(e).splitlines()[0][:120]
            raise CheckpointError(self.checkpoint / "model.safetensors", f"unusable: {reason}") from None
        try:
            self.pre, self.post = make_pre_post_processors(cfg, pretrained_path=str(self.checkpoint))
        except (json.JSONDecodeError, OSError, KeyError, ValueError) as e:
            raise CheckpointError(
                self.checkpoint / "policy_preprocessor.json", f"unusable ({type(e).__name__})"
            ) from None
        self.config = cfg
        self.phase = "policy"

    @property
    def cameras(self) -> list[str]:
        """The env camera names the policy reads (``observation.images.<name>``)."""
        return [k.rsplit(".", 1)[1] for k in self.config.camera_keys]

    @property
    def done(self) -> bool:
        # A policy has no script end: the caller's predicate or step limit ends the skill.
        return False

    def reset(self, seed: int | None = None) -> None:
        self.policy.reset()
        self.pre.reset()
        self.post.reset()
        torch.manual_seed(0 if seed is None else int(seed))

    @torch.no_grad()
    def act(self, obs: dict[str, Any], info: dict[str, Any] | None = None) -> np.ndarray:
        """The next action (float64, the env's layout) from the raw observation."""
        batch = self.pre(preprocess_observation(obs))
        action = self.post(self.policy.select_action(batch))
        out = action.squeeze(0).cpu().numpy().astype(np.float64)
        if not np.all(np.isfinite(out)):
            raise PolicyError(f"expert {self.config.expert}: non-finite action from {self.checkpoint}")
        return out
