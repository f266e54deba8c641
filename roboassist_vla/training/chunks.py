"""Training samples from a decoded dataset: the frame, the state and the next ``chunk_size`` actions.

Normalisation is LeRobot's MEAN_STD, ``(x - mean) / (std + 1e-8)``, with the standard deviation
floored at ``STD_FLOOR`` so a joint that never moves in the demonstrations (the thumb's yaw) cannot
turn sensor noise into large inputs; the floored statistics are the ones the shipped processor
carries, so training and inference normalise alike.
"""

from __future__ import annotations

import numpy as np
import torch
from lerobot.utils.constants import ACTION, OBS_STATE
from torch import Tensor

from roboassist_vla.training.frame_cache import DecodedDataset

STD_FLOOR = 1e-2


def normalization_stats(ds: DecodedDataset) -> dict[str, dict[str, np.ndarray]]:
    """Mean/std of state and action (floored std), in LeRobot's stats layout."""
    out: dict[str, dict[str, np.ndarray]] = {}
    for key in (OBS_STATE, ACTION):
        s = ds.stats[key]
        out[key] = {
            "mean": np.asarray(s["mean"], dtype=np.float32),
            "std": np.maximum(np.asarray(s["std"], dtype=np.float32), STD_FLOOR),
            "min": np.asarray(s["min"], dtype=np.float32),
            "max": np.asarray(s["max"], dtype=np.float32),
        }
    return out


class ChunkSampler:
    """Batches of (frames, normalised state, normalised action chunk, padding mask) from one dataset.

    ``episodes`` restricts the samples to those episodes (a validation split holds the rest out).
    """

    def __init__(self, ds: DecodedDataset, chunk_size: int, episodes: np.ndarray | None = None) -> None:
        self.ds, self.chunk_size = ds, chunk_size
        stats = normalization_stats(ds)
        self.state = (ds.state - stats[OBS_STATE]["mean"]) / (stats[OBS_STATE]["std"] + 1e-8)
        self.action = (ds.action - stats[ACTION]["mean"]) / (stats[ACTION]["std"] + 1e-8)
        eps = np.arange(ds.n_episodes) if episodes is None else np.asarray(episodes)
        self.frame_ids = np.concatenate(
            [np.arange(ds.episode_starts[e], ds.episode_starts[e + 1]) for e in eps]
        )
        # Each frame's episode end, so chunks stop (padded) at the episode boundary.
        ends = np.empty(ds.n_frames, dtype=np.int64)
        for e in range(ds.n_episodes):
            ends[ds.episode_starts[e] : ds.episode_starts[e + 1]] = ds.episode_starts[e + 1]
        self.episode_end = ends

    def __len__(self) -> int:
        return len(self.frame_ids)

    def targets(self, idx: np.ndarray) -> dict[str, Tensor]:
        """State, action chunk and padding mask of frames ``idx`` (dataset frame indices)."""
        steps = idx[:, None] + np.arange(self.chunk_size)[None, :]
        is_pad = steps >= self.episode_end[idx][:, None]
        steps = np.minimum(steps, self.episode_end[idx][:, None] - 1)  # pad with the last action
        return {
            OBS_STATE: torch.from_numpy(self.state[idx]),
            ACTION: torch.from_numpy(self.action[steps]),
            "action_is_pad": torch.from_numpy(is_pad),
        }

    def frames(self, idx: np.ndarray) -> dict[str, Tensor]:
        """Frames of ``idx`` as LeRobot image tensors ``[B, 3, H, W]`` in [0, 1], per camera key."""
        raw = torch.from_numpy(np.ascontiguousarray(self.ds.frames[np.sort(idx)]))
        raw = raw[torch.from_numpy(np.argsort(np.argsort(idx)))]  # memmap reads want sorted indices
        return {
            cam: raw[:, c].permute(0, 3, 1, 2).float().div_(255.0) for c, cam in enumerate(self.ds.cameras)
        }

    def batch(self, idx: np.ndarray) -> dict[str, Tensor]:
        return {**self.frames(idx), **self.targets(idx)}
