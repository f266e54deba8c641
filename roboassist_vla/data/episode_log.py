"""Per-episode metadata beside a LeRobot dataset: ``meta/roboassist_episodes.jsonl``.

LeRobot's episode table has no user columns, so the seed, object, source and success of each
episode are kept in a JSON-lines sidecar, one line per durable episode, flushed and fsynced before
the recorder reports the episode saved. Lines for episodes the dataset does not hold (a crash
between the two writes) are ignored on read.
"""

from __future__ import annotations

import json
import os
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

SIDECAR = Path("meta") / "roboassist_episodes.jsonl"


@dataclass(frozen=True)
class EpisodeInfo:
    """What is known about one episode besides its frames.

    Attributes:
        seed: the seed that reproduces the episode.
        source: ``scripted``, ``teleop`` or ``augmented``.
        success: the task's success predicate at the end of the episode.
        object: object class, for grasp datasets.
        extra: anything else worth keeping (e.g. the source episode of an augmented one).
    """

    seed: int
    source: str
    success: bool
    object: str | None = None
    extra: dict[str, Any] = field(default_factory=dict)


def append_episode_info(root: Path, episode_index: int, info: EpisodeInfo) -> None:
    path = root / SIDECAR
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("a") as f:
        f.write(json.dumps({"episode_index": episode_index, **asdict(info)}) + "\n")
        f.flush()
        os.fsync(f.fileno())


def read_episode_infos(root: Path, total_episodes: int) -> list[dict[str, Any]]:
    """Sidecar records of the dataset's episodes, in episode order (last write wins)."""
    path = root / SIDECAR
    records: dict[int, dict[str, Any]] = {}
    if path.is_file():
        for line in path.read_text().splitlines():
            try:
                record = json.loads(line)
            except json.JSONDecodeError:  # a line torn by a crash mid-write
                continue
            if 0 <= record.get("episode_index", -1) < total_episodes:
                records[record["episode_index"]] = record
    return [records[i] for i in sorted(records)]
