"""``--policy.type=roboassist_expert``: the configuration of one RoboAssist action expert.

An expert is the shared backbone (a small convolutional encoder per camera view ending in spatial
soft-argmax keypoints, a proprioception encoder, and a trunk conditioned on the expert's id) and one
head that predicts a chunk of future actions. The paper fine-tunes GR00T N1.7 into such experts; this
backbone is sized so that the whole stage-wise recipe trains on a 2-core CPU (see the model card of
each shipped checkpoint for the measured cost).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from lerobot.configs import NormalizationMode, PreTrainedConfig
from lerobot.optim.optimizers import AdamWConfig

from roboassist_vla.policies.errors import PolicyConfigError
from roboassist_vla.policies.experts import EXPERT_NAMES

# The proprioception input always has both arms' slots (left 13, right 13, envs/layout.py order), so
# one- and two-hand experts share the encoder: a right-arm state fills the right half.
STATE_SLOTS = 26


@PreTrainedConfig.register_subclass("roboassist_expert")
@dataclass
class RoboAssistExpertConfig(PreTrainedConfig):
    """One action expert on the shared backbone.

    Args:
        expert: which expert this policy is (a name of :data:`~roboassist_vla.policies.experts.EXPERTS`);
            it selects the trunk's conditioning embedding.
        expert_names: the conditioning vocabulary of the backbone (every expert of stage 1).
        chunk_size: actions predicted per call, control steps (30 Hz).
        n_action_steps: actions executed from one chunk before the next call.
        temporal_ensemble_coeff: ACT's temporal ensembling weight (requires ``n_action_steps=1``);
            None executes chunks open-loop for ``n_action_steps``.
        image_size: side of the square frames the encoder sees, pixels (inputs are resized to it).
        conv_channels: output channels of the encoder's convolutions (the first has stride 2, 5x5;
            the second stride 2, 3x3; the rest stride 1, 3x3).
        keypoints: spatial soft-argmax keypoints per camera view (2 numbers each, image coordinates
            in [-1, 1]).
        trunk_dim: width of the trunk and of the feature the head reads.
        head_hidden: width of the head's hidden layer.
        dropout: dropout in the trunk and head (training only).
        shift_pixels: random-shift augmentation of each frame in training, pixels (0: off).
        freeze_encoder: keep the camera encoders fixed (stage 2 fine-tunes trunk and head only).
    """

    expert: str = "grasp_bottle"
    expert_names: list[str] = field(default_factory=lambda: list(EXPERT_NAMES))
    n_obs_steps: int = 1
    chunk_size: int = 20
    n_action_steps: int = 10
    temporal_ensemble_coeff: float | None = None

    normalization_mapping: dict[str, NormalizationMode] = field(
        default_factory=lambda: {
            "VISUAL": NormalizationMode.IDENTITY,
            "STATE": NormalizationMode.MEAN_STD,
            "ACTION": NormalizationMode.MEAN_STD,
        }
    )

    image_size: int = 96
    conv_channels: list[int] = field(default_factory=lambda: [16, 32, 64, 64])
    keypoints: int = 32
    trunk_dim: int = 256
    head_hidden: int = 512
    dropout: float = 0.1
    shift_pixels: int = 4
    freeze_encoder: bool = False

    optimizer_lr: float = 1e-3
    optimizer_weight_decay: float = 1e-4

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.expert not in self.expert_names:
            raise PolicyConfigError("policy.expert", self.expert, f"one of {self.expert_names}")
        if self.n_obs_steps != 1:
            raise PolicyConfigError("policy.n_obs_steps", self.n_obs_steps, "1")
        if not 1 <= self.n_action_steps <= self.chunk_size:
            raise PolicyConfigError(
                "policy.n_action_steps",
                self.n_action_steps,
                f"1 <= n_action_steps <= chunk_size={self.chunk_size}",
            )
        if self.temporal_ensemble_coeff is not None and self.n_action_steps != 1:
            raise PolicyConfigError(
                "policy.n_action_steps", self.n_action_steps, "1 with temporal_ensemble_coeff set"
            )
        if len(self.conv_channels) < 2 or min(self.conv_channels) < 1:
            raise PolicyConfigError("policy.conv_channels", self.conv_channels, "at least 2 positive widths")
        if self.image_size < 16:
            raise PolicyConfigError("policy.image_size", self.image_size, ">= 16")

    def get_optimizer_preset(self) -> AdamWConfig:
        return AdamWConfig(lr=self.optimizer_lr, weight_decay=self.optimizer_weight_decay)

    def get_scheduler_preset(self) -> None:
        return None

    def validate_features(self) -> None:
        if not self.image_features:
            raise PolicyConfigError(
                "policy.input_features", list(self.input_features), "at least one observation.images.<camera>"
            )
        if self.robot_state_feature is None or self.robot_state_feature.shape[0] not in (13, STATE_SLOTS):
            shape = None if self.robot_state_feature is None else self.robot_state_feature.shape
            raise PolicyConfigError("policy.input_features[observation.state]", shape, "shape (13,) or (26,)")

    @property
    def camera_keys(self) -> list[str]:
        return sorted(self.image_features)

    @property
    def observation_delta_indices(self) -> None:
        return None

    @property
    def action_delta_indices(self) -> list[int]:
        return list(range(self.chunk_size))

    @property
    def reward_delta_indices(self) -> None:
        return None
