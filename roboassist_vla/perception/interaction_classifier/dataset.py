"""Frame dataset of the learned L2 monitor: its splits, their seeds and the ``.npz`` layout.

Each split is a range of episode seeds (train, val and test disjoint, none of them a benchmark seed,
1000 + i: :data:`BENCHMARK_SEEDS`); its episodes (the handover expert's, at 30 Hz, the global +
right-wrist frames of every L2 tick labelled by the geometric monitor) are recorded by
:mod:`roboassist_vla.eval.interaction_frames`, which runs the runtime's handover episodes.

Stored per split as one ``.npz``: ``images`` (N, n_cameras, H, W, 3) uint8, ``ego`` (N, 9) float32
(m/s), ``labels`` (N,) (1 = risk), ``episode`` (N,) the seed, ``tick`` (N,) the L2 tick in the episode;
beside it a JSON summary (:func:`save_split`).
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from roboassist_vla.paths import outputs_root
from roboassist_vla.perception.interaction_classifier import DEFAULT_CAMERAS
from roboassist_vla.safety.interaction_monitor import InteractionState

BENCHMARK_SEEDS = (1000, 1100)  # bench/handover_monitor.py's held-out seeds: never in a split


@dataclass
class FrameDatasetConfig:
    """Which seeds make each split, and how frames are rendered (pixels, cameras)."""

    train_seeds: tuple[int, int] = (0, 100)  # [start, stop) of the seed range
    val_seeds: tuple[int, int] = (500, 524)
    test_seeds: tuple[int, int] = (2000, 2024)
    width: int = 64
    height: int = 64
    cameras: tuple[str, ...] = DEFAULT_CAMERAS
    workers: int = 1
    output_dir: Path = field(default_factory=lambda: outputs_root() / "interaction_frames_handover")

    def split_seeds(self, split: str) -> list[int]:
        start, stop = {"train": self.train_seeds, "val": self.val_seeds, "test": self.test_seeds}[split]
        seeds = list(range(start, stop))
        clash = [s for s in seeds if BENCHMARK_SEEDS[0] <= s < BENCHMARK_SEEDS[1]]
        if clash:
            raise ValueError(f"{split} seeds {clash[:3]}... are the benchmark's held-out seeds")
        return seeds


@dataclass
class Episode:
    """One recorded episode: per L2 tick its frames, the robot's arm velocity and the geometric label."""

    seed: int
    kind: str
    object_class: str
    images: np.ndarray  # (T, n_cameras, H, W, 3) uint8
    ego: np.ndarray  # (T, 9) float32, m/s
    labels: np.ndarray  # (T,) int8, 1 = risk (geometric)
    trigger_index: int | None  # L2 tick of the hazard's trigger (the last still tick), None: no hazard
    delivered: bool
    states: tuple[InteractionState, ...] = ()  # each tick's L2 state, when asked to keep them


def _episode_summary(e: Episode) -> dict[str, object]:
    return {"kind": e.kind, "class": e.object_class, "frames": len(e.labels), "risk": int(e.labels.sum()),
            "trigger": e.trigger_index, "delivered": e.delivered}  # fmt: skip


def save_split(
    path: Path,
    episodes: Sequence[Episode],
    cameras: Sequence[str],
    split: str,
    seeds: Sequence[int],
    skipped: Mapping[int, str],
) -> Path:
    """Write ``episodes`` as split ``split`` to ``path`` (``.npz``) and its summary beside it (``.json``:
    seeds, frame counts, the seeds ``skipped`` with their reason, each episode's kind and class)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez(
        path,
        images=np.concatenate([e.images for e in episodes]),
        ego=np.concatenate([e.ego for e in episodes]),
        labels=np.concatenate([e.labels for e in episodes]),
        episode=np.concatenate([np.full(len(e.labels), e.seed, np.int32) for e in episodes]),
        tick=np.concatenate([np.arange(len(e.labels), dtype=np.int32) for e in episodes]),
        cameras=np.array(cameras),
    )
    summary = {
        "split": split,
        "seeds": list(seeds),
        "frames": int(sum(len(e.labels) for e in episodes)),
        "risk_frames": int(sum(int(e.labels.sum()) for e in episodes)),
        "skipped": dict(skipped),
        "episodes": {e.seed: _episode_summary(e) for e in episodes},
    }
    path.with_suffix(".json").write_text(json.dumps(summary, indent=1))
    return path
