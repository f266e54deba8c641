"""The learned L2 monitor's network: a tiny CNN on two consecutive frames of the global + wrist cameras,
with the robot's own arm velocity beside them.

Why frame changes: the ground truth (:mod:`roboassist_vla.safety.monitors.geometric`) is about distance
*and* velocity (approach speed, sudden hand motion), and a single image carries no velocity. The
image input of one observation is, per camera c, the change of its frame over one control tick
(Δt = 33 ms in the handover loop at 30 Hz):

    input = concat_c [ pool_k((x_c(t) − x_c(t−Δt)) / 255) ]   → (3 · n_cameras, H / k, W / k)

with ``pool_k`` the mean over k × k pixel blocks (``InteractionCNN.pool``; 1 = none); with
``n_lags = 2`` the change over two ticks, x_c(t) − x_c(t − 2Δt), follows as 3 · n_cameras more
channels (in the 64 × 64 global view a fast hand moves only a pixel or two per tick). The frames
themselves are left out on purpose: with them the network memorised the training episodes'
appearance and stayed at chance on validation seeds.

Why the robot's velocity (:func:`ego_motion`): most of the change in the wrist view, and much of it in
the global view, is the robot's own arm moving (approach, release, retract, avoidance), which a
surgeon's hand motion must be told apart from. The robot knows its arm's velocity from its joint
encoders (forward kinematics), so the network is given it: the world-frame linear velocities (m/s)
of the right upper arm, forearm and hand (:data:`EGO_PARTS`, the capsule midpoints of the L2 state),
9 numbers. Nothing of the surgeon's privileged state enters.

The first frame of a sequence uses itself as the previous one (a zero change, as the geometric
monitor reports zero velocity on its first read).

Network: four 3×3 conv blocks (stride 2, BatchNorm, ReLU; 16-24-32-48 channels), global pooling
(mean, or mean and max: a hand moving in a small part of the view is a local change that a mean
dilutes), the ego-motion vector appended, a hidden layer (optional), dropout, a linear head to two
logits (safe, risk). Tens of thousands of parameters at any input size.
"""

from __future__ import annotations

import itertools

import numpy as np
import torch
from torch import nn

from roboassist_vla.safety.exceptions import InvalidSignalError
from roboassist_vla.safety.interaction_monitor import InteractionState

LABELS = ("safe", "risk")
EGO_PARTS = ("robot_right_upper_arm", "robot_right_forearm", "robot_right_hand")
N_EGO = 3 * len(EGO_PARTS)


def ego_motion(state: InteractionState | None) -> np.ndarray:
    """(9,) float32: the world-frame velocities (m/s) of :data:`EGO_PARTS` in ``state``, in that order."""
    if state is None:
        raise InvalidSignalError("state", "the ego-motion input needs the robot's own parts; got None")
    velocity = {part.name: part.velocity for part in state.robot}
    missing = [name for name in EGO_PARTS if name not in velocity]
    if missing:
        raise InvalidSignalError("InteractionState.robot", f"no {missing} (needs {list(EGO_PARTS)})")
    return np.concatenate([velocity[name] for name in EGO_PARTS]).astype(np.float32)


def encode_batch(
    current: np.ndarray, previous: np.ndarray, pool: int = 1, earlier: np.ndarray | None = None
) -> np.ndarray:
    """(B, n_cameras, H, W, 3) uint8 current and previous frames → (B, 3 · n_cameras, H / pool, W / pool)
    float32; with ``earlier`` (the frames one tick before ``previous``) the change over those two ticks
    follows as 3 · n_cameras more channels."""
    change = (current.astype(np.float32) - previous.astype(np.float32)) * (1.0 / 255.0)  # (B, n, H, W, 3)
    if earlier is not None:  # a fast hand moves twice as far in two ticks: visible at lower resolution
        change = np.concatenate([change, (current.astype(np.float32) - earlier) * (1.0 / 255.0)], axis=1)
    b, n, h, w, c = change.shape
    if pool > 1:
        h, w = h // pool, w // pool
        change = change.reshape(b, n, h, pool, w, pool, c).mean(axis=(3, 5))
    return np.ascontiguousarray(change.transpose(0, 1, 4, 2, 3).reshape(b, n * c, h, w))


def encode(
    current: np.ndarray, previous: np.ndarray, pool: int = 1, earlier: np.ndarray | None = None
) -> np.ndarray:
    """(n_cameras, H, W, 3) uint8 frames → (3 · n_cameras · (1 or 2), H / pool, W / pool), as
    :func:`encode_batch`."""
    return encode_batch(current[None], previous[None], pool, None if earlier is None else earlier[None])[0]


def _block(c_in: int, c_out: int) -> nn.Sequential:
    return nn.Sequential(
        nn.Conv2d(c_in, c_out, 3, stride=2, padding=1, bias=False),
        nn.BatchNorm2d(c_out),
        nn.ReLU(inplace=True),
    )


class InteractionCNN(nn.Module):
    """(B, 3 · n_cameras, H, W) frame changes [+ (B, n_ego) ego motion, m/s] → (B, 2) logits over
    :data:`LABELS`. ``global_pool``: ``"mean"`` or ``"meanmax"``; ``hidden`` 0: a linear head."""

    def __init__(
        self,
        n_cameras: int = 2,
        widths: tuple[int, ...] = (16, 24, 32, 48),
        dropout: float = 0.2,
        pool: int = 1,
        n_ego: int = 0,
        global_pool: str = "mean",
        hidden: int = 0,
        n_lags: int = 1,
    ):
        super().__init__()
        if global_pool not in ("mean", "meanmax"):
            raise ValueError(f"global_pool {global_pool!r}: 'mean' or 'meanmax'")
        self.n_cameras, self.widths, self.pool = n_cameras, tuple(widths), pool
        self.n_ego, self.global_pool, self.hidden, self.n_lags = n_ego, global_pool, hidden, n_lags
        chans = (3 * n_cameras * n_lags, *widths)
        self.features = nn.Sequential(*(_block(a, b) for a, b in itertools.pairwise(chans)))
        width = widths[-1] * (2 if global_pool == "meanmax" else 1) + n_ego
        # Flatten first: the same state-dict keys as weights files made before the ego input.
        layers: list[nn.Module] = [nn.Flatten(), nn.Dropout(dropout)]
        if hidden:
            layers += [nn.Linear(width, hidden), nn.ReLU(inplace=True)]
            width = hidden
        self.head = nn.Sequential(*layers, nn.Linear(width, len(LABELS)))

    def forward(self, x: torch.Tensor, ego: torch.Tensor | None = None) -> torch.Tensor:
        f = self.features(x)
        pooled = [f.mean(dim=(2, 3))]
        if self.global_pool == "meanmax":
            pooled.append(f.amax(dim=(2, 3)))
        if self.n_ego:
            if ego is None:
                raise InvalidSignalError("ego", f"this network needs the robot's {self.n_ego} velocities")
            pooled.append(ego)
        return self.head(torch.cat(pooled, dim=1))

    def config(self) -> dict[str, object]:
        """The constructor's arguments (bar dropout), for the weights file."""
        return {"n_cameras": self.n_cameras, "widths": list(self.widths), "pool": self.pool,
                "n_ego": self.n_ego, "global_pool": self.global_pool, "hidden": self.hidden,
                "n_lags": self.n_lags}  # fmt: skip


def n_parameters(model: nn.Module) -> int:
    return sum(p.numel() for p in model.parameters())
