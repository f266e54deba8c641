"""The learned L2 monitor's network: a tiny CNN on two consecutive frames of the global + wrist cameras.

Why frame changes: the ground truth (:mod:`roboassist_vla.safety.monitors.geometric`) is about distance
*and* velocity (approach speed, sudden hand motion), and a single image carries no velocity. The
input of one observation is, per camera c, the change of its frame over one control tick
(Δt = 20.8 ms in the sim loop):

    input = concat_c [ pool_k((x_c(t) − x_c(t−Δt)) / 255) ]   → (3 · n_cameras, H / k, W / k)

with ``pool_k`` the mean over k × k pixel blocks (``InteractionCNN.pool``; 1 = none).

The frames themselves are left out on purpose: with them (frame + change, 12 channels) the network
memorised the training episodes' appearance (train loss 0.004) and stayed at chance on the
validation seeds (balanced accuracy 0.58). The change carries the signal (mean |change| of the
wrist view: 1.5 on safe frames, 3.4 on risk frames, 8-bit units), but the network still over-fits
it after about one epoch (see the weights' JSON); pooling (k = 2) is the next thing to try.

The first frame of a sequence uses itself as the previous one (a zero change, as the geometric
monitor reports zero velocity on its first read).

Network: four 3×3 conv blocks (stride 2, BatchNorm, ReLU; 16-24-32-48 channels), global average
pooling, dropout, a linear head to two logits (safe, risk). About 28 k parameters at any input size.
"""

from __future__ import annotations

import itertools

import numpy as np
import torch
from torch import nn

LABELS = ("safe", "risk")


def encode_batch(current: np.ndarray, previous: np.ndarray, pool: int = 1) -> np.ndarray:
    """(B, n_cameras, H, W, 3) uint8 current and previous frames → (B, 3 · n_cameras, H / pool, W / pool)
    float32."""
    change = (current.astype(np.float32) - previous.astype(np.float32)) * (1.0 / 255.0)  # (B, n, H, W, 3)
    b, n, h, w, c = change.shape
    if pool > 1:
        h, w = h // pool, w // pool
        change = change.reshape(b, n, h, pool, w, pool, c).mean(axis=(3, 5))
    return np.ascontiguousarray(change.transpose(0, 1, 4, 2, 3).reshape(b, n * c, h, w))


def encode(current: np.ndarray, previous: np.ndarray, pool: int = 1) -> np.ndarray:
    """(n_cameras, H, W, 3) uint8 current and previous frames → (3 · n_cameras, H / pool, W / pool)."""
    return encode_batch(current[None], previous[None], pool)[0]


def _block(c_in: int, c_out: int) -> nn.Sequential:
    return nn.Sequential(
        nn.Conv2d(c_in, c_out, 3, stride=2, padding=1, bias=False),
        nn.BatchNorm2d(c_out),
        nn.ReLU(inplace=True),
    )


class InteractionCNN(nn.Module):
    """(B, 3 · n_cameras, H, W) → (B, 2) logits over :data:`LABELS`."""

    def __init__(
        self,
        n_cameras: int = 2,
        widths: tuple[int, ...] = (16, 24, 32, 48),
        dropout: float = 0.2,
        pool: int = 1,
    ):
        super().__init__()
        self.n_cameras, self.widths, self.pool = n_cameras, tuple(widths), pool
        chans = (3 * n_cameras, *widths)
        self.features = nn.Sequential(*(_block(a, b) for a, b in itertools.pairwise(chans)))
        self.head = nn.Sequential(nn.Flatten(), nn.Dropout(dropout), nn.Linear(widths[-1], len(LABELS)))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.head(self.features(x).mean(dim=(2, 3)))


def n_parameters(model: nn.Module) -> int:
    return sum(p.numel() for p in model.parameters())
