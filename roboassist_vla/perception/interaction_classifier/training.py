"""Training, evaluation and the weights file of the learned L2 monitor (CPU, deterministic given a seed).

Data: the ``.npz`` splits of :mod:`.dataset`. Each sample is one frame with its predecessor in the
same episode (:func:`previous_index`), encoded by :func:`~.model.encode`.

Class balance: risk frames are a minority (the dangerous instants of each episode), so each epoch
draws its samples with replacement, weighted 1 / (frequency of the class): the batches are balanced
in expectation and every frame stays in play. Optimiser AdamW, cosine learning-rate decay; the
epoch kept is the one with the best balanced accuracy on the validation seeds.

Decision threshold: the backend answers *risk* when p(risk) ≥ ``threshold``, the value in
[0.05, 0.5] with the best *validation* balanced accuracy (mean of risk recall and safe recall: with
risk a ~10 % minority this weighs a missed risk ~9× a needless pause); the test split never
influences it.

Weights file (``torch.save`` of plain tensors and numbers, loadable with ``weights_only=True``):
``state_dict``, and ``meta``: cameras, image size, network widths, threshold.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from torch import nn
from tqdm import tqdm

from roboassist_vla.perception.interaction_classifier.config import DEFAULT_WEIGHTS, TrainConfig
from roboassist_vla.perception.interaction_classifier.model import InteractionCNN, encode_batch, n_parameters


@dataclass
class FrameSplit:
    """One split in memory: ``images`` (N, n_cameras, H, W, 3) uint8, ``labels`` (N,) 1 = risk."""

    images: np.ndarray
    labels: np.ndarray
    episode: np.ndarray
    tick: np.ndarray
    cameras: tuple[str, ...]

    @classmethod
    def load(cls, path: Path) -> FrameSplit:
        with np.load(path) as z:
            return cls(z["images"], z["labels"].astype(np.int64), z["episode"], z["tick"],
                       tuple(str(c) for c in z["cameras"]))  # fmt: skip

    def __len__(self) -> int:
        return len(self.labels)

    def previous_index(self) -> np.ndarray:
        """For each frame, the index of the frame one tick earlier in its episode (itself if none)."""
        idx = np.arange(len(self))
        prev = idx - 1
        ok = (
            (prev >= 0)
            & (self.episode[np.maximum(prev, 0)] == self.episode)
            & (self.tick[np.maximum(prev, 0)] == self.tick - 1)
        )
        return np.where(ok, prev, idx)

    def batch(self, indices: np.ndarray, prev: np.ndarray, pool: int = 1) -> torch.Tensor:
        return torch.from_numpy(encode_batch(self.images[indices], self.images[prev[indices]], pool))


@dataclass(frozen=True)
class Metrics:
    """Binary metrics with risk as the positive class (counts and rates)."""

    n: int
    risk_frames: int
    accuracy: float
    risk_recall: float
    risk_precision: float
    balanced_accuracy: float
    tp: int
    fp: int
    tn: int
    fn: int


def metrics(labels: np.ndarray, predicted: np.ndarray) -> Metrics:
    """Risk-positive metrics of ``predicted`` (1 = risk) against ``labels``; NaN where undefined."""
    labels, predicted = np.asarray(labels).astype(bool), np.asarray(predicted).astype(bool)
    tp, fp = int(np.sum(labels & predicted)), int(np.sum(~labels & predicted))
    tn, fn = int(np.sum(~labels & ~predicted)), int(np.sum(labels & ~predicted))
    recall = tp / (tp + fn) if tp + fn else math.nan
    specificity = tn / (tn + fp) if tn + fp else math.nan
    return Metrics(
        n=len(labels), risk_frames=tp + fn, accuracy=(tp + tn) / max(len(labels), 1), risk_recall=recall,
        risk_precision=tp / (tp + fp) if tp + fp else math.nan,
        balanced_accuracy=(recall + specificity) / 2, tp=tp, fp=fp, tn=tn, fn=fn,
    )  # fmt: skip


@torch.no_grad()
def risk_probabilities(model: nn.Module, split: FrameSplit, batch_size: int = 256) -> np.ndarray:
    """p(risk) of every frame of ``split`` (eval mode)."""
    model.eval()
    prev, out = split.previous_index(), []
    for start in range(0, len(split), batch_size):
        idx = np.arange(start, min(start + batch_size, len(split)))
        out.append(torch.softmax(model(split.batch(idx, prev, model.pool)), dim=1)[:, 1].numpy())
    return np.concatenate(out) if out else np.zeros(0)


def choose_threshold(labels: np.ndarray, p_risk: np.ndarray) -> float:
    """The threshold in [0.05, 0.5] (steps of 0.01) with the best balanced accuracy (ties: the lowest)."""
    grid = np.round(np.arange(0.05, 0.501, 0.01), 2)
    scores = [metrics(labels, p_risk >= t).balanced_accuracy for t in grid]
    return float(grid[int(np.nanargmax(scores))])


@dataclass
class TrainResult:
    model: InteractionCNN
    losses: list[float]  # training loss per optimiser step
    threshold: float
    val: Metrics
    best_epoch: int
    seconds: float


def train(train_split: FrameSplit, val_split: FrameSplit, cfg: TrainConfig) -> TrainResult:
    """Train from scratch (see the module docstring); deterministic for a given ``cfg.seed``."""
    torch.set_num_threads(cfg.threads)
    torch.manual_seed(cfg.seed)
    gen = torch.Generator().manual_seed(cfg.seed)
    model = InteractionCNN(n_cameras=len(train_split.cameras), pool=cfg.pool)
    counts = np.bincount(train_split.labels, minlength=2).astype(float)
    weights = torch.from_numpy(1.0 / np.maximum(counts, 1.0))[train_split.labels]
    steps_per_epoch = max(1, len(train_split) // cfg.batch_size)
    total = (
        steps_per_epoch * cfg.epochs
        if cfg.max_steps is None
        else min(cfg.max_steps, steps_per_epoch * cfg.epochs)
    )
    opt = torch.optim.AdamW(model.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, max_lr=cfg.lr, total_steps=total, pct_start=0.15)
    loss_fn = nn.CrossEntropyLoss()
    prev = train_split.previous_index()
    losses: list[float] = []
    best: tuple[float, int, dict] = (-1.0, -1, {})
    start = time.perf_counter()
    bar = tqdm(total=total, desc="train-monitor", unit="step")
    for epoch in range(cfg.epochs):
        model.train()
        order = torch.multinomial(weights, steps_per_epoch * cfg.batch_size, replacement=True, generator=gen)
        for step in range(steps_per_epoch):
            if len(losses) >= total:
                break
            idx = order[step * cfg.batch_size : (step + 1) * cfg.batch_size].numpy()
            x, y = train_split.batch(idx, prev, cfg.pool), torch.from_numpy(train_split.labels[idx])
            loss = loss_fn(model(x), y)
            opt.zero_grad()
            loss.backward()
            opt.step()
            sched.step()
            losses.append(loss.item())
            bar.update(1)
            bar.set_postfix(epoch=epoch, loss=f"{np.mean(losses[-20:]):.3f}")
        p = risk_probabilities(model, val_split)
        score = metrics(val_split.labels, p >= 0.5).balanced_accuracy
        if score > best[0]:
            best = (score, epoch, {k: v.clone() for k, v in model.state_dict().items()})
        if len(losses) >= total:
            break
    bar.close()
    model.load_state_dict(best[2])
    p = risk_probabilities(model, val_split)
    threshold = choose_threshold(val_split.labels, p)
    return TrainResult(model, losses, threshold, metrics(val_split.labels, p >= threshold), best[1],
                       time.perf_counter() - start)  # fmt: skip


def save_weights(path: Path, model: InteractionCNN, cameras: tuple[str, ...], size_hw: tuple[int, int],
                 threshold: float) -> None:  # fmt: skip
    """The weights file of the module docstring."""
    meta = {"cameras": list(cameras), "height": size_hw[0], "width": size_hw[1], "widths": list(model.widths),
            "pool": model.pool, "threshold": threshold, "n_parameters": n_parameters(model)}  # fmt: skip
    path.parent.mkdir(parents=True, exist_ok=True)
    torch.save({"state_dict": model.state_dict(), "meta": meta}, path)


def load_weights(path: Path = DEFAULT_WEIGHTS) -> tuple[InteractionCNN, dict]:
    """(model in eval mode, meta) from a weights file."""
    blob = torch.load(path, map_location="cpu", weights_only=True)
    meta = blob["meta"]
    model = InteractionCNN(len(meta["cameras"]), tuple(meta["widths"]), pool=int(meta.get("pool", 1)))
    model.load_state_dict(blob["state_dict"])
    return model.eval(), meta


def write_report(path: Path, report: dict) -> None:
    """The JSON next to the weights: how they were made and what they measured."""
    path.write_text(json.dumps(report, indent=1, default=float) + "\n")
