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
    threads: int = 1
    pool: int = 2  # k × k mean pooling of the frame change before the network (1 = full resolution)
    widths: tuple[int, ...] = (16, 24, 32, 48)  # conv channels per stride-2 block
    ego: bool = True  # give the network the robot's own arm velocity (model.ego_motion)
    global_pool: str = "meanmax"  # "mean" or "meanmax" over the last feature map
    hidden: int = 32  # hidden units of the head (0: linear)
    lags: int = 1  # frame changes over 1 tick, or over 1 and 2 ticks (2)
    dropout: float = 0.2
    onset_weight: float = 1.0  # sampling weight of a risk run's first frames (training.onset_mask)
    onset_ticks: int = 3
    max_false_alarm: float = 0.02  # validation false-alarm budget of the threshold
    max_steps: int | None = None  # stop after this many optimiser steps (smoke runs)
