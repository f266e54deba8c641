"""Stage 1's model: one shared backbone and a head per expert of the corpus.

An exported expert (:class:`RoboAssistExpertPolicy`) is this backbone plus its own head, so a
stage-1 state dict maps onto it key for key (``backbone.*`` and ``heads.<name>.*`` -> ``head.*``).
"""

from __future__ import annotations

import dataclasses

import torch
from lerobot.configs import FeatureType, PolicyFeature
from lerobot.utils.constants import ACTION, OBS_STATE
from torch import Tensor, nn

from roboassist_vla.policies.errors import PolicyConfigError
from roboassist_vla.policies.roboassist_expert.backbone import ExpertHead, SharedBackbone, random_shift
from roboassist_vla.policies.roboassist_expert.configuration_roboassist_expert import RoboAssistExpertConfig
from roboassist_vla.policies.roboassist_expert.modeling_roboassist_expert import chunk_l1
from roboassist_vla.training.frame_cache import DecodedDataset


def expert_config(base: RoboAssistExpertConfig, ds: DecodedDataset, expert: str) -> RoboAssistExpertConfig:
    """``base`` made the config of ``expert``, with the features of its dataset."""
    h, w = ds.frames.shape[2:4]
    inputs = {cam: PolicyFeature(FeatureType.VISUAL, (3, int(h), int(w))) for cam in ds.cameras}
    inputs[OBS_STATE] = PolicyFeature(FeatureType.STATE, (ds.state.shape[1],))
    outputs = {ACTION: PolicyFeature(FeatureType.ACTION, (ds.action.shape[1],))}
    return dataclasses.replace(base, expert=expert, input_features=inputs, output_features=outputs)


class CorpusModel(nn.Module):
    """The shared backbone with one head per expert; ``forward`` trains on one expert's batch."""

    def __init__(self, base: RoboAssistExpertConfig, datasets: dict[str, DecodedDataset]) -> None:
        super().__init__()
        first = next(iter(datasets.values()))
        for name, ds in datasets.items():
            if ds.cameras != first.cameras:
                raise PolicyConfigError(f"corpus[{name}].cameras", ds.cameras, f"the corpus' {first.cameras}")
        self.config = expert_config(base, first, next(iter(datasets)))
        self.backbone = SharedBackbone(self.config)
        self.heads = nn.ModuleDict(
            {n: ExpertHead(self.config, ds.action.shape[1]) for n, ds in datasets.items()}
        )
        self.expert_index = {n: self.config.expert_names.index(n) for n in datasets}

    def forward(
        self, expert: str, batch: dict[str, Tensor], generator: torch.Generator | None = None
    ) -> Tensor:
        # Augment in training only, as the exported policy does: validation sees the frames as recorded.
        shift = self.config.shift_pixels if self.training else 0
        frames = {k: random_shift(batch[k], shift, generator) for k in self.config.camera_keys}
        features = self.backbone.camera_features(frames)
        ids = torch.full((features.shape[0],), self.expert_index[expert], dtype=torch.long)
        predicted = self.heads[expert](self.backbone.trunk(features, batch[OBS_STATE], ids))
        return chunk_l1(predicted, batch[ACTION], batch["action_is_pad"])


def expert_state_dict(corpus_state: dict[str, Tensor], expert: str) -> dict[str, Tensor]:
    """The weights of ``expert``'s policy (backbone + its head) out of a stage-1 state dict."""
    out = {k: v for k, v in corpus_state.items() if k.startswith("backbone.")}
    prefix = f"heads.{expert}."
    out |= {"head." + k[len(prefix) :]: v for k, v in corpus_state.items() if k.startswith(prefix)}
    return out
