"""``RoboAssistExpertPolicy``: the shared backbone and one expert head, as a LeRobot policy.

Inference follows ACT: a chunk of ``chunk_size`` actions per call, executed ``n_action_steps`` at a
time from a queue, or blended by ACT's temporal ensembler when ``temporal_ensemble_coeff`` is set.
Training loss: L1 between the predicted and the demonstrated chunk of normalised actions, padding
(steps past the episode's end) masked out.
"""

from __future__ import annotations

from collections import deque

import torch
import torch.nn.functional as F  # noqa: N812  (torch convention)
from lerobot.policies.act.modeling_act import ACTTemporalEnsembler
from lerobot.policies.pretrained import PreTrainedPolicy
from lerobot.utils.constants import ACTION, OBS_STATE
from torch import Tensor

from roboassist_vla.policies.roboassist_expert.backbone import ExpertHead, SharedBackbone, random_shift
from roboassist_vla.policies.roboassist_expert.configuration_roboassist_expert import RoboAssistExpertConfig

# Batch key of cached camera-encoder outputs ``[B, F]`` (stage 2 trains on them, encoders frozen).
CAMERA_FEATURES = "observation.camera_features"


class RoboAssistExpertPolicy(PreTrainedPolicy):
    config_class = RoboAssistExpertConfig
    name = "roboassist_expert"

    def __init__(self, config: RoboAssistExpertConfig, **kwargs) -> None:
        super().__init__(config)
        config.validate_features()
        self.config = config
        self.backbone = SharedBackbone(config)
        self.head = ExpertHead(config, config.action_feature.shape[0])
        for param in self.backbone.encoders.parameters():
            param.requires_grad_(not config.freeze_encoder)
        # Derived from the config, so not part of the checkpoint.
        self.register_buffer(
            "expert_id", torch.tensor(config.expert_names.index(config.expert)), persistent=False
        )
        self.reset()

    def get_optim_params(self) -> list[torch.nn.Parameter]:
        return [p for p in self.parameters() if p.requires_grad]

    def reset(self) -> None:
        if self.config.temporal_ensemble_coeff is not None:
            self.temporal_ensembler = ACTTemporalEnsembler(
                self.config.temporal_ensemble_coeff, self.config.chunk_size
            )
        self._action_queue: deque[Tensor] = deque(maxlen=self.config.n_action_steps)

    def camera_features(self, batch: dict[str, Tensor], augment: bool = False) -> Tensor:
        """The camera encoders' output for a batch (what stage 2 caches per frame)."""
        frames = {k: batch[k] for k in self.config.camera_keys}
        if augment:
            frames = {k: random_shift(v, self.config.shift_pixels) for k, v in frames.items()}
        return self.backbone.camera_features(frames)

    def chunk_from_features(self, camera_features: Tensor, state: Tensor) -> Tensor:
        """Normalised action chunk ``[B, chunk_size, action_dim]`` from cached camera features."""
        ids = self.expert_id.expand(state.shape[0])
        return self.head(self.backbone.trunk(camera_features, state, ids))

    @torch.no_grad()
    def predict_action_chunk(self, batch: dict[str, Tensor], **kwargs) -> Tensor:
        self.eval()
        return self.chunk_from_features(self.camera_features(batch), batch[OBS_STATE])

    @torch.no_grad()
    def select_action(self, batch: dict[str, Tensor], **kwargs) -> Tensor:
        self.eval()
        if self.config.temporal_ensemble_coeff is not None:
            return self.temporal_ensembler.update(self.predict_action_chunk(batch))
        if not self._action_queue:
            chunk = self.predict_action_chunk(batch)[:, : self.config.n_action_steps]
            self._action_queue.extend(chunk.transpose(0, 1))
        return self._action_queue.popleft()

    def forward(self, batch: dict[str, Tensor]) -> tuple[Tensor, dict]:
        """Training loss; a batch may carry precomputed ``CAMERA_FEATURES`` instead of frames (stage 2)."""
        if CAMERA_FEATURES in batch:
            features = batch[CAMERA_FEATURES]
        else:
            features = self.camera_features(batch, augment=self.training)
        predicted = self.chunk_from_features(features, batch[OBS_STATE])
        loss = chunk_l1(predicted, batch[ACTION], batch.get("action_is_pad"))
        return loss, {"l1_loss": float(loss.detach())}


def chunk_l1(predicted: Tensor, target: Tensor, is_pad: Tensor | None) -> Tensor:
    """Mean L1 over the valid (not padded) steps of a chunk."""
    err = F.l1_loss(predicted, target, reduction="none")
    if is_pad is None:
        return err.mean()
    valid = (~is_pad).unsqueeze(-1).to(err.dtype)
    return (err * valid).sum() / (valid.sum() * err.shape[-1]).clamp_min(1.0)
