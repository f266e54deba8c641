"""What a collection root holds: per dataset, episodes, frames, success per source, disk size.

Read from the v3 metadata (``meta/info.json``) and the episode sidecar alone, so summarising a large
corpus decodes no video and loads no Parquet.
"""

from __future__ import annotations

import json
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

from roboassist_vla.data.episode_log import read_episode_infos

INFO = Path("meta") / "info.json"


@dataclass(frozen=True)
class DatasetSummary:
    """One dataset. ``per_source``: source -> (episodes, successes); sizes in bytes."""

    repo_id: str
    root: Path
    episodes: int
    frames: int
    fps: int
    disk_bytes: int
    per_source: dict[str, tuple[int, int]] = field(default_factory=dict)
    objects: tuple[str, ...] = ()

    @property
    def bytes_per_episode(self) -> float:
        return self.disk_bytes / self.episodes if self.episodes else 0.0


def find_datasets(root: Path) -> list[Path]:
    """Every LeRobot dataset folder under ``root`` (``root`` itself included), sorted."""
    root = Path(root)
    return sorted(p.parent.parent for p in root.glob("**/meta/info.json"))


def disk_bytes(folder: Path) -> int:
    return sum(p.stat().st_size for p in folder.rglob("*") if p.is_file())


def summarize(dataset_root: Path, repo_id: str | None = None) -> DatasetSummary:
    info = json.loads((dataset_root / INFO).read_text())
    episodes = int(info.get("total_episodes", 0))
    records = read_episode_infos(dataset_root, episodes)
    per_source: Counter[str] = Counter()
    successes: Counter[str] = Counter()
    for r in records:
        per_source[r["source"]] += 1
        successes[r["source"]] += bool(r["success"])
    if len(records) < episodes:  # episodes written by a tool that keeps no sidecar
        per_source["unknown"] += episodes - len(records)
    objects = tuple(sorted({r["object"] for r in records if r.get("object")}))
    return DatasetSummary(
        repo_id=repo_id or f"{dataset_root.parent.name}/{dataset_root.name}",
        root=dataset_root, episodes=episodes, frames=int(info.get("total_frames", 0)),
        fps=int(info.get("fps", 0)), disk_bytes=disk_bytes(dataset_root),
        per_source={s: (n, successes[s]) for s, n in sorted(per_source.items())}, objects=objects,
    )  # fmt: skip


def format_table(summaries: list[DatasetSummary]) -> str:
    """A fixed-width table, one row per dataset and a total row."""
    header = f"{'dataset':28s} {'episodes':>8s} {'frames':>8s} {'size MB':>8s} {'KB/ep':>7s}"
    header += "  success by source"
    lines = [header]
    for s in summaries:
        sources = ", ".join(
            f"{src} {ok}/{n} ({100.0 * ok / n:.0f}%)" for src, (n, ok) in s.per_source.items()
        )
        lines.append(
            f"{s.repo_id:28s} {s.episodes:8d} {s.frames:8d} {s.disk_bytes / 1e6:8.2f} "
            f"{s.bytes_per_episode / 1e3:7.1f}  {sources or '-'}"
        )
    total_bytes = sum(s.disk_bytes for s in summaries)
    lines.append(
        f"{'total (' + str(len(summaries)) + ' datasets)':28s} {sum(s.episodes for s in summaries):8d} "
        f"{sum(s.frames for s in summaries):8d} {total_bytes / 1e6:8.2f}"
    )
    return "\n".join(lines)
