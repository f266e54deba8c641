"""The shared backbone: camera encoders, proprioception encoder and the expert-conditioned trunk.

Frames: ``[B, 3, H, W]`` floats in [0, 1] (LeRobot's image convention), resized to the configured
side. State: normalised joint positions in the 26 slots of both arms (envs/layout.py order). The
trunk's output is the feature every expert head reads.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F  # noqa: N812  (torch convention)
from lerobot.policies.diffusion.modeling_diffusion import SpatialSoftmax
from torch import Tensor, nn

from roboassist_vla.policies.roboassist_expert.configuration_roboassist_expert import (
    STATE_SLOTS,
    RoboAssistExpertConfig,
)


def _conv_stack(channels: list[int]) -> nn.Sequential:
    layers: list[nn.Module] = []
    c_in = 3
    for i, c in enumerate(channels):
        # Two strided layers bring 96 px to a 24 px map: fine enough for centimetre keypoints, cheap
        # enough for a CPU (the cost per frame is dominated by the stride-1 layers at 24 px).
        kernel, stride = (5, 2) if i == 0 else (3, 2 if i == 1 else 1)
        layers += [
            nn.Conv2d(c_in, c, kernel, stride, kernel // 2),
            nn.GroupNorm(min(8, c // 4), c),
            nn.ReLU(),
        ]
        c_in = c
    return nn.Sequential(*layers)


class CameraEncoder(nn.Module):
    """One camera view -> spatial soft-argmax keypoints (where) + mean-pooled channels (what)."""

    def __init__(self, config: RoboAssistExpertConfig) -> None:
        super().__init__()
        self.size = config.image_size
        self.convs = _conv_stack(config.conv_channels)
        with torch.no_grad():
            shape = self.convs(torch.zeros(1, 3, self.size, self.size)).shape[1:]
        self.keypoints = SpatialSoftmax(tuple(shape), num_kp=config.keypoints)
        self.out_dim = 2 * config.keypoints + config.conv_channels[-1]

    def forward(self, frames: Tensor) -> Tensor:
        if frames.shape[-1] != self.size or frames.shape[-2] != self.size:
            frames = F.interpolate(frames, size=(self.size, self.size), mode="bilinear", align_corners=False)
        maps = self.convs((frames - 0.5) * 4.0)
        return torch.cat([self.keypoints(maps).flatten(1), maps.mean(dim=(2, 3))], dim=1)


def random_shift(frames: Tensor, pixels: int, generator: torch.Generator | None = None) -> Tensor:
    """DrQ-style augmentation: each frame shifted by up to ``pixels`` in x and y (edge-replicated)."""
    if pixels <= 0:
        return frames
    b, _, h, w = frames.shape
    padded = F.pad(frames, (pixels,) * 4, mode="replicate")
    offsets = torch.randint(0, 2 * pixels + 1, (b, 2), generator=generator)
    rows = torch.arange(h).view(1, h, 1) + offsets[:, 0].view(b, 1, 1)
    cols = torch.arange(w).view(1, 1, w) + offsets[:, 1].view(b, 1, 1)
    idx = (rows * (w + 2 * pixels) + cols).view(b, 1, h * w).expand(-1, frames.shape[1], -1)
    return padded.flatten(2).gather(2, idx).view_as(frames)


def pad_state(state: Tensor) -> Tensor:
    """A 13-dim (right arm + hand) or 26-dim (both) state in the 26 slots of both arms."""
    if state.shape[-1] == STATE_SLOTS:
        return state
    return torch.cat([torch.zeros_like(state), state], dim=-1)


class SharedBackbone(nn.Module):
    """Camera encoders + proprioception + trunk, FiLM-conditioned on the expert's id.

    ``camera_features`` is what stage 2 caches (the frozen encoders' output per frame); ``trunk``
    maps it, the state and the expert id to the head's input.
    """

    def __init__(self, config: RoboAssistExpertConfig) -> None:
        super().__init__()
        self.camera_keys = config.camera_keys
        self.encoders = nn.ModuleDict({k.replace(".", "_"): CameraEncoder(config) for k in self.camera_keys})
        self.camera_dim = sum(e.out_dim for e in self.encoders.values())
        self.state_encoder = nn.Sequential(nn.Linear(STATE_SLOTS, 64), nn.ReLU())
        d = config.trunk_dim
        self.fuse = nn.Sequential(nn.Linear(self.camera_dim + 64, d), nn.LayerNorm(d), nn.ReLU())
        self.film = nn.Embedding(len(config.expert_names), 2 * d)
        nn.init.zeros_(self.film.weight)  # start unconditioned: scale 1, shift 0
        self.out = nn.Sequential(nn.Linear(d, d), nn.ReLU(), nn.Dropout(config.dropout))

    def camera_features(self, frames: dict[str, Tensor]) -> Tensor:
        return torch.cat([self.encoders[k.replace(".", "_")](frames[k]) for k in self.camera_keys], dim=1)

    def trunk(self, camera_features: Tensor, state: Tensor, expert_id: Tensor) -> Tensor:
        h = self.fuse(torch.cat([camera_features, self.state_encoder(pad_state(state))], dim=1))
        gamma, beta = self.film(expert_id).chunk(2, dim=-1)
        return self.out(h * (1 + gamma) + beta)


class ExpertHead(nn.Module):
    """Backbone feature -> a chunk of ``chunk_size`` normalised actions of ``action_dim``."""

    def __init__(self, config: RoboAssistExpertConfig, action_dim: int) -> None:
        super().__init__()
        self.chunk_size, self.action_dim = config.chunk_size, action_dim
        self.net = nn.Sequential(
            nn.Linear(config.trunk_dim, config.head_hidden),
            nn.ReLU(),
            nn.Dropout(config.dropout),
            nn.Linear(config.head_hidden, config.chunk_size * action_dim),
        )

    def forward(self, feature: Tensor) -> Tensor:
        return self.net(feature).view(-1, self.chunk_size, self.action_dim)
