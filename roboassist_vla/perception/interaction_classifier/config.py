"""Torch-free settings of the learned monitor: where the committed weights live, how training runs."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

WEIGHTS_DIR = Path(__file__).resolve().parent.parent / "weights"
DEFAULT_WEIGHTS = WEIGHTS_DIR / "interaction_cnn.pt"


@dataclass
class TrainConfig:
    """Optimisation of :class:`~.model.InteractionCNN`; ``seed`` fixes init, sampling and dropout."""

    epochs: int = 10
    batch_size: int = 64
    lr: float = 3e-3
    weight_decay: float = 1e-4
    seed: int = 0
    threads: int = 2
    pool: int = 1  # k × k mean pooling of the frame change before the network (1 = full resolution)
    max_steps: int | None = None  # stop after this many optimiser steps (smoke runs)
