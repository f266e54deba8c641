"""Training, evaluation and the weights file of the learned L2 monitor (CPU, deterministic given a seed).

Data: the ``.npz`` splits of :mod:`.dataset`. Each sample is one frame with its predecessor in the
same episode (:func:`previous_index`), encoded by :func:`~.model.encode`, and the robot's ego motion
on that tick (:func:`~.model.ego_motion`; splits recorded without it carry an empty one).

Class balance: risk frames are a minority (the dangerous instants of each episode), so each epoch
draws its samples with replacement, weighted 1 / (frequency of the class): the batches are balanced
in expectation and every frame stays in play. The first risk frames of each hazard
(:func:`onset_mask`) weigh ``onset_weight`` times more: a hazard is caught or missed there.
Optimiser AdamW, one-cycle learning-rate schedule; the epoch kept is the one with the best validation
risk recall within the false-alarm budget (below).

Decision threshold (:func:`choose_threshold`): the backend answers *risk* when p(risk) ≥
``threshold``, the value with the best *validation* risk recall among those whose validation false
alarms (risk answered on a geometric-safe tick) stay within ``max_false_alarm`` (the issue's 2 %):
a pause is cheap but a monitor that pauses every handover is useless, so the false-alarm budget is
the constraint and recall what is bought with it. The test split never influences it. The
one-number baseline (:func:`pixel_change`) is calibrated by the same rule.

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
    ego: np.ndarray | None = None  # (N, 9) m/s; None: recorded without it, (N, 0)

    def __post_init__(self) -> None:
        if self.ego is None:
            self.ego = np.zeros((len(self.labels), 0), np.float32)

    @classmethod
    def load(cls, path: Path) -> FrameSplit:
        with np.load(path) as z:
            ego = z["ego"].astype(np.float32) if "ego" in z.files else None
            return cls(z["images"], z["labels"].astype(np.int64), z["episode"], z["tick"],
                       tuple(str(c) for c in z["cameras"]), ego)  # fmt: skip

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

    def batch(
        self, indices: np.ndarray, prev: np.ndarray, pool: int = 1, lags: int = 1
    ) -> tuple[torch.Tensor, ...]:
        """(frame changes over 1 [and 2] ticks, ego motion) of ``indices``."""
        earlier = self.images[prev[prev[indices]]] if lags == 2 else None
        x = torch.from_numpy(encode_batch(self.images[indices], self.images[prev[indices]], pool, earlier))
        return x, torch.from_numpy(np.ascontiguousarray(self.ego[indices]))


@dataclass(frozen=True)
class Metrics:
    """Binary metrics with risk as the positive class (counts and rates)."""

    n: int
    risk_frames: int
    accuracy: float
    risk_recall: float
    risk_precision: float
    balanced_accuracy: float
    false_alarm_rate: float  # risk answered on safe frames, over safe frames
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
        balanced_accuracy=(recall + specificity) / 2,
        false_alarm_rate=fp / (fp + tn) if fp + tn else math.nan, tp=tp, fp=fp, tn=tn, fn=fn,
    )  # fmt: skip


@torch.no_grad()
def risk_probabilities(model: nn.Module, split: FrameSplit, batch_size: int = 256) -> np.ndarray:
    """p(risk) of every frame of ``split`` (eval mode)."""
    model.eval()
    prev, out = split.previous_index(), []
    for start in range(0, len(split), batch_size):
        idx = np.arange(start, min(start + batch_size, len(split)))
        x, ego = split.batch(idx, prev, model.pool, model.n_lags)
        out.append(torch.softmax(model(x, ego if model.n_ego else None), dim=1)[:, 1].numpy())
    return np.concatenate(out) if out else np.zeros(0)


def pixel_change(split: FrameSplit, camera: str = "right_wrist") -> np.ndarray:
    """The one-number baseline's score of every frame: mean |x(t) − x(t−Δt)| of ``camera`` (8-bit units)."""
    c = split.cameras.index(camera)
    prev = split.previous_index()
    out = np.empty(len(split), np.float32)
    for start in range(0, len(split), 1024):  # in chunks: the whole split's float copy is GBs
        idx = np.arange(start, min(start + 1024, len(split)))
        cur, old = split.images[idx, c].astype(np.int16), split.images[prev[idx], c].astype(np.int16)
        out[idx] = np.abs(cur - old).mean(axis=(1, 2, 3))
    return out


def choose_threshold(labels: np.ndarray, score: np.ndarray, max_false_alarm: float = 0.02,
                     grid: np.ndarray | None = None) -> float:  # fmt: skip
    """The threshold (risk when ``score`` ≥ it) with the best recall among those whose false-alarm rate
    on ``labels``' safe frames is ≤ ``max_false_alarm`` (ties: the highest); ``grid`` defaults to
    [0.01, 0.99] in steps of 0.01 (probabilities). None qualifies: the one with the fewest false alarms."""
    grid = np.round(np.arange(0.01, 0.991, 0.01), 2) if grid is None else np.asarray(grid)
    labels = np.asarray(labels).astype(bool)
    recall, false_alarm = [], []
    for t in grid:
        m = metrics(labels, score >= t)
        recall.append(m.risk_recall)
        false_alarm.append(np.nan_to_num(m.false_alarm_rate))
    recall_a, fa = np.nan_to_num(np.array(recall)), np.array(false_alarm)
    ok = fa <= max_false_alarm
    if not ok.any():
        return float(grid[int(np.argmin(fa))])
    best = np.max(recall_a[ok])
    return float(grid[np.flatnonzero(ok & (recall_a == best))[-1]])


def onset_mask(split: FrameSplit, ticks: int) -> np.ndarray:
    """True on the first ``ticks`` frames of every run of risk frames in an episode: the instants a
    hazard has to be caught in (the benchmark allows 100 ms, 3 ticks at 30 Hz)."""
    onset = np.zeros(len(split), bool)
    prev = split.previous_index()
    run = 0
    for i in range(len(split)):  # frames are stored in episode order
        run = (run + 1 if prev[i] != i and split.labels[prev[i]] else 1) if split.labels[i] else 0
        onset[i] = 0 < run <= ticks
    return onset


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
    model = InteractionCNN(n_cameras=len(train_split.cameras), widths=tuple(cfg.widths), pool=cfg.pool,
                           dropout=cfg.dropout,
                           n_ego=train_split.ego.shape[1] if cfg.ego else 0, global_pool=cfg.global_pool,
                           hidden=cfg.hidden, n_lags=cfg.lags)  # fmt: skip
    counts = np.bincount(train_split.labels, minlength=2).astype(float)
    weights = torch.from_numpy(1.0 / np.maximum(counts, 1.0))[train_split.labels]
    weights = weights * torch.from_numpy(
        np.where(onset_mask(train_split, cfg.onset_ticks), cfg.onset_weight, 1.0)
    )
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
            (x, ego), y = (
                train_split.batch(idx, prev, cfg.pool, cfg.lags),
                torch.from_numpy(train_split.labels[idx]),
            )
            loss = loss_fn(model(x, ego if model.n_ego else None), y)
            opt.zero_grad()
            loss.backward()
            opt.step()
            sched.step()
            losses.append(loss.item())
            bar.update(1)
            bar.set_postfix(epoch=epoch, loss=f"{np.mean(losses[-20:]):.3f}")
        p = risk_probabilities(model, val_split)
        score = metrics(val_split.labels, p >= choose_threshold(val_split.labels, p, cfg.max_false_alarm))
        score = float(np.nan_to_num(score.risk_recall))
        print(f"epoch {epoch}: val risk recall {score:.3f} at <= {cfg.max_false_alarm:.0%} false alarms")
        if score > best[0]:
            best = (score, epoch, {k: v.clone() for k, v in model.state_dict().items()})
        if len(losses) >= total:
            break
    bar.close()
    model.load_state_dict(best[2])
    p = risk_probabilities(model, val_split)
    threshold = choose_threshold(val_split.labels, p, cfg.max_false_alarm)
    return TrainResult(model, losses, threshold, metrics(val_split.labels, p >= threshold), best[1],
                       time.perf_counter() - start)  # fmt: skip


def save_weights(path: Path, model: InteractionCNN, cameras: tuple[str, ...], size_hw: tuple[int, int],
                 threshold: float) -> None:  # fmt: skip
    """The weights file of the module docstring."""
    meta = {"cameras": list(cameras), "height": size_hw[0], "width": size_hw[1], **model.config(),
            "threshold": threshold, "n_parameters": n_parameters(model)}  # fmt: skip
    path.parent.mkdir(parents=True, exist_ok=True)
    torch.save({"state_dict": model.state_dict(), "meta": meta}, path)


def load_weights(path: Path = DEFAULT_WEIGHTS) -> tuple[InteractionCNN, dict]:
    """(model in eval mode, meta) from a weights file."""
    blob = torch.load(path, map_location="cpu", weights_only=True)
    meta = blob["meta"]
    model = InteractionCNN(len(meta["cameras"]), tuple(meta["widths"]), pool=int(meta.get("pool", 1)),
                           n_ego=int(meta.get("n_ego", 0)), global_pool=str(meta.get("global_pool", "mean")),
                           hidden=int(meta.get("hidden", 0)), n_lags=int(meta.get("n_lags", 1)))  # fmt: skip
    model.load_state_dict(blob["state_dict"])
    return model.eval(), meta


def write_report(path: Path, report: dict) -> None:
    """The JSON next to the weights: how they were made and what they measured."""
    path.write_text(json.dumps(report, indent=1, default=float) + "\n")
