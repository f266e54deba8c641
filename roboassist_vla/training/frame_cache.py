"""A LeRobot dataset decoded once into arrays: frames, states and actions of every episode.

Training reads every frame many times; decoding AV1 per sample (LeRobotDataset's ``__getitem__``)
costs more than our encoder's forward pass, so each dataset's videos are decoded sequentially once
into a uint8 ``.npy`` cache, keyed by a fingerprint of the dataset's metadata and data files (a
re-recorded or resumed dataset gets a new cache).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

import av
import numpy as np
import pyarrow.parquet as pq

from roboassist_vla.policies.errors import CheckpointError, PolicyConfigError


@dataclass
class DecodedDataset:
    """One skill dataset in memory.

    Attributes:
        repo_id: the dataset's id.
        cameras: the ``observation.images.<camera>`` keys, sorted.
        frames: ``[N, n_cameras, H, W, 3]`` uint8 (a read-only memory map of the cache file).
        state, action: ``[N, D]`` float32, envs/layout.py order and units.
        episode_starts: ``[E + 1]`` frame offsets of each episode (episode e is ``starts[e]:starts[e+1]``).
        episode_seeds: the seed of each episode (from ``meta/roboassist_episodes.jsonl``; -1 unknown).
        stats: LeRobot's ``meta/stats.json`` (the normalisation statistics).
    """

    repo_id: str
    cameras: list[str]
    frames: np.ndarray
    state: np.ndarray
    action: np.ndarray
    episode_starts: np.ndarray
    episode_seeds: np.ndarray
    stats: dict

    @property
    def n_episodes(self) -> int:
        return len(self.episode_starts) - 1

    @property
    def n_frames(self) -> int:
        return len(self.state)


def _fingerprint(root: Path) -> str:
    h = hashlib.sha256()
    for p in sorted(
        [*root.glob("meta/**/*.parquet"), *root.glob("data/**/*.parquet"), root / "meta/info.json"]
    ):
        st = p.stat()
        h.update(f"{p.relative_to(root)}:{st.st_size}:{st.st_mtime_ns}".encode())
    return h.hexdigest()[:16]


def _decode(path: Path, start_s: float, n: int, fps: int) -> np.ndarray:
    """``n`` RGB frames of ``path`` from ``start_s`` on (one episode's span of a video file)."""
    out: list[np.ndarray] = []
    with av.open(str(path)) as container:
        stream = container.streams.video[0]
        for frame in container.decode(stream):
            t = float(frame.pts * stream.time_base)
            if t < start_s - 0.5 / fps:
                continue
            out.append(frame.to_ndarray(format="rgb24"))
            if len(out) == n:
                break
    if len(out) != n:
        raise CheckpointError(
            path, f"video holds {len(out)} frames from {start_s:.3f} s, the episode needs {n}"
        )
    return np.stack(out)


def load_decoded(root: Path, repo_id: str, cache_dir: Path) -> DecodedDataset:
    """The dataset at ``root/repo_id`` decoded into arrays, from the cache when it is current."""
    ds_root = root / repo_id
    if not (ds_root / "meta/info.json").exists():
        raise PolicyConfigError("corpus", str(ds_root), "a LeRobot dataset folder (meta/info.json missing)")
    info = json.loads((ds_root / "meta/info.json").read_text())
    fps = int(info["fps"])
    cameras = sorted(k for k, v in info["features"].items() if v["dtype"] == "video")
    episodes = pq.read_table(sorted(ds_root.glob("meta/episodes/**/*.parquet"))).to_pylist()
    episodes.sort(key=lambda e: e["episode_index"])
    data = pq.read_table(
        sorted(ds_root.glob("data/**/*.parquet")), columns=["index", "observation.state", "action"]
    )
    order = np.argsort(np.asarray(data["index"]))
    state = np.asarray(data["observation.state"].to_pylist(), dtype=np.float32)[order]
    action = np.asarray(data["action"].to_pylist(), dtype=np.float32)[order]
    starts = np.asarray([e["dataset_from_index"] for e in episodes] + [episodes[-1]["dataset_to_index"]])
    seeds = _episode_seeds(ds_root, [e["episode_index"] for e in episodes])

    key = f"{repo_id.replace('/', '__')}-{_fingerprint(ds_root)}"
    cache = cache_dir / f"{key}.npy"
    if not cache.exists():
        h, w = info["features"][cameras[0]]["shape"][:2]
        cache_dir.mkdir(parents=True, exist_ok=True)
        tmp = cache.with_suffix(".partial.npy")
        frames = np.lib.format.open_memmap(
            tmp, mode="w+", dtype=np.uint8, shape=(int(starts[-1]), len(cameras), int(h), int(w), 3)
        )
        for e in episodes:
            a, b = e["dataset_from_index"], e["dataset_to_index"]
            for c, cam in enumerate(cameras):
                video = ds_root / info["video_path"].format(
                    video_key=cam,
                    chunk_index=e[f"videos/{cam}/chunk_index"],
                    file_index=e[f"videos/{cam}/file_index"],
                )
                frames[a:b, c] = _decode(video, e[f"videos/{cam}/from_timestamp"], b - a, fps)
        frames.flush()
        del frames
        tmp.rename(cache)
    frames = np.load(cache, mmap_mode="r")
    stats = json.loads((ds_root / "meta/stats.json").read_text())
    return DecodedDataset(repo_id, cameras, frames, state, action, starts, seeds, stats)


def _episode_seeds(ds_root: Path, indices: list[int]) -> np.ndarray:
    log = ds_root / "meta/roboassist_episodes.jsonl"
    by_index: dict[int, int] = {}
    if log.exists():
        for line in log.read_text().splitlines():
            if line.strip():
                r = json.loads(line)
                by_index[int(r["episode_index"])] = int(r.get("seed", -1))
    return np.asarray([by_index.get(i, -1) for i in indices], dtype=np.int64)
