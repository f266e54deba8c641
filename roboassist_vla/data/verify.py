"""Is a recorded LeRobot v3 dataset whole? Every file read, every episode accounted for.

Parquet keeps no checksums of its values (200 overwritten bytes can load as other numbers) and a
truncated or garbled file shows only when a reader reaches it, as a long traceback. So
:func:`verify_dataset` reads the dataset the way its users will and reports each problem with the
file and the episodes it holds:

* ``meta/info.json`` parses and names the episode and frame totals;
* every episode-metadata and data Parquet file reads in full; episode indices are 0..N-1 with N the
  metadata's total, each episode's rows in the data are its ``length`` frames numbered 0..length-1
  with global indices ``dataset_from_index``..``dataset_to_index``, and the lengths add up to the
  total frames;
* the first and the last frame of every episode decode from each of its videos;
* every file matches the SHA-256 and size the recorder wrote at save time
  (:mod:`roboassist_vla.data.manifest`), and no dataset file is missing from that manifest.

A dataset recorded without a manifest (by stock LeRobot) is checked by everything but the checksums,
and says so.
"""

from __future__ import annotations

import json
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from roboassist_vla.data.exceptions import DataError
from roboassist_vla.data.manifest import MANIFEST, file_digest, read_manifest

INFO = Path("meta") / "info.json"
EPISODES_GLOB = "meta/episodes/*/*.parquet"
# Dataset-level files a save rewrites before its episode's own: newer than the manifest after a kill.
REWRITTEN_FIRST = ("meta/tasks.parquet",)
# Seconds a decoded frame's time may differ from the asked-for time (half a frame at 30 fps).
FRAME_TOLERANCE_S = 1.0 / 60.0


@dataclass(frozen=True)
class Problem:
    """One thing wrong: the file (relative to the dataset root), the episodes it holds, what."""

    file: str
    what: str
    episodes: tuple[int, ...] = ()
    interrupted: bool = False
    """What a save cut short leaves in a sound dataset: a file not yet in the manifest, or the task
    table, which a save rewrites before anything else (and which is checked to read)."""

    def line(self) -> str:
        held = ""
        if self.episodes:
            shown = ", ".join(str(e) for e in self.episodes[:5]) + (" ..." if len(self.episodes) > 5 else "")
            held = f" (episode{'s' if len(self.episodes) > 1 else ''} {shown})"
        return f"{self.file}{held}: {self.what}"


@dataclass
class VerifyReport:
    """What :func:`verify_dataset` found; ``ok`` when nothing is wrong."""

    root: Path
    episodes: int = 0
    frames: int = 0
    files_checked: int = 0
    videos_decoded: int = 0
    checksums: bool = False
    problems: list[Problem] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.problems

    @property
    def corrupt(self) -> list[Problem]:
        """The problems other than an interrupted save's traces (see :attr:`Problem.interrupted`)."""
        return [p for p in self.problems if not p.interrupted]

    def line(self) -> str:
        checks = "checksums ok" if self.checksums else "no checksum manifest (recorded without one)"
        if not self.ok:
            return f"{self.root}: {len(self.problems)} problem(s); first: {self.problems[0].line()}"
        return (
            f"{self.root}: ok ({self.episodes} episodes, {self.frames} frames, {self.files_checked} files, "
            f"{self.videos_decoded} video frames decoded, {checks})"
        )


def _read_parquet(path: Path) -> Any:
    import pyarrow.parquet as pq

    return pq.read_table(path)


REQUIRED_COLUMNS = ("episode_index", "length", "data/chunk_index", "data/file_index", "dataset_from_index",
                    "dataset_to_index", "meta/episodes/chunk_index", "meta/episodes/file_index")  # fmt: skip


def _episode_rows(root: Path, report: VerifyReport) -> list[dict[str, Any]]:
    rows: list[dict[str, Any]] = []
    for path in sorted(root.glob(EPISODES_GLOB)):
        report.files_checked += 1
        rel = path.relative_to(root).as_posix()
        try:
            table = _read_parquet(path)
        except Exception as err:  # any reader failure is this file's corruption
            report.problems.append(Problem(rel, f"unreadable Parquet ({_short(err)})"))
            continue
        missing = [c for c in REQUIRED_COLUMNS if c not in table.column_names]
        if missing:
            report.problems.append(Problem(rel, f"episode metadata without the columns {missing}"))
            continue
        keep = [c for c in table.column_names if not c.startswith("stats/")]
        for row in table.select(keep).to_pylist():
            if any(row[c] is None for c in REQUIRED_COLUMNS):
                report.problems.append(Problem(rel, "an episode row with empty required fields"))
                continue
            rows.append(row)
    return rows


def referenced_files(root: Path | str) -> set[str] | None:
    """The episode files (data, videos, episode metadata) the dataset's metadata lists, or None when
    the metadata cannot be read whole."""
    root = Path(root)
    report = VerifyReport(root)
    try:
        info = json.loads((root / INFO).read_text())
        rows = _episode_rows(root, report)
        return None if report.problems else set(_owners(info, rows))
    except (OSError, ValueError, KeyError, TypeError):
        return None


def _short(err: BaseException) -> str:
    text = str(err).strip().splitlines()
    return f"{type(err).__name__}: {text[0]}" if text else type(err).__name__


def _check_episode_table(rows: list[dict[str, Any]], info: dict, report: VerifyReport) -> None:
    total = int(info.get("total_episodes", 0))
    indices = sorted(int(r["episode_index"]) for r in rows)
    if indices != list(range(total)):
        missing = sorted(set(range(total)) - set(indices))
        extra = sorted(set(indices) - set(range(total)) | {i for i in indices if indices.count(i) > 1})
        report.problems.append(Problem(
            "meta/episodes", f"episode indices do not match total_episodes={total} "
            f"(missing {missing[:5]}, unexpected or repeated {extra[:5]})", tuple(missing + extra),
        ))  # fmt: skip
    frames = sum(int(r["length"]) for r in rows)
    if frames != int(info.get("total_frames", 0)):
        report.problems.append(
            Problem(
                "meta/info.json", f"total_frames={info.get('total_frames')} but the episodes hold {frames}"
            )
        )


def _check_data(root: Path, info: dict, rows: list[dict[str, Any]], report: VerifyReport) -> None:
    by_file: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for r in rows:
        rel = info["data_path"].format(chunk_index=r["data/chunk_index"], file_index=r["data/file_index"])
        by_file[rel].append(r)
    for rel, episodes in sorted(by_file.items()):
        held = tuple(sorted(int(r["episode_index"]) for r in episodes))
        report.files_checked += 1
        if not (root / rel).is_file():
            report.problems.append(Problem(rel, "missing", held))
            continue
        try:
            table = _read_parquet(root / rel).select(["episode_index", "frame_index", "index"])
        except Exception as err:  # any reader failure is this file's corruption
            report.problems.append(Problem(rel, f"unreadable Parquet ({_short(err)})", held))
            continue
        columns = table.to_pydict()
        frames: dict[int, list[tuple[int, int]]] = defaultdict(list)
        for ep, frame, index in zip(
            columns["episode_index"], columns["frame_index"], columns["index"], strict=True
        ):
            frames[int(ep)].append((int(frame), int(index)))
        for r in episodes:
            ep, length = int(r["episode_index"]), int(r["length"])
            got = sorted(frames.pop(ep, []))
            expected = [(i, int(r["dataset_from_index"]) + i) for i in range(length)]
            if got != expected:
                report.problems.append(Problem(
                    rel, f"{len(got)} rows of this episode, frame/global indices other than the "
                    f"metadata's {length} frames from index {r['dataset_from_index']}", (ep,),
                ))  # fmt: skip
        if frames:
            report.problems.append(
                Problem(rel, f"rows of episodes the metadata does not list: {sorted(frames)}")
            )


def _decode_at(container: Any, stream: Any, timestamp: float) -> bool:
    """Whether a frame within :data:`FRAME_TOLERANCE_S` of ``timestamp`` (s) decodes."""
    container.seek(max(int(timestamp / stream.time_base), 0), stream=stream, backward=True)
    for frame in container.decode(stream):
        if frame.time is None:
            continue
        if frame.time >= timestamp - FRAME_TOLERANCE_S:
            frame.to_ndarray(format="rgb24")
            return abs(frame.time - timestamp) <= FRAME_TOLERANCE_S
    return False


def _check_videos(root: Path, info: dict, rows: list[dict[str, Any]], report: VerifyReport) -> None:
    import av
    import av.logging

    fps = float(info.get("fps", 30))
    keys = [k for k, f in info.get("features", {}).items() if f.get("dtype") == "video"]
    wanted: dict[str, list[tuple[int, float, float]]] = defaultdict(list)  # file -> (episode, first, last)
    for r in rows:
        for key in keys:
            chunk, file_ = r.get(f"videos/{key}/chunk_index"), r.get(f"videos/{key}/file_index")
            if chunk is None or file_ is None:
                report.problems.append(
                    Problem("meta/episodes", f"no {key} video listed", (int(r["episode_index"]),))
                )
                continue
            rel = info["video_path"].format(video_key=key, chunk_index=chunk, file_index=file_)
            first = float(r[f"videos/{key}/from_timestamp"])
            last = first + (int(r["length"]) - 1) / fps
            wanted[rel].append((int(r["episode_index"]), first, last))
    previous = av.logging.get_level()
    # A damaged video makes the decoders log to stderr: the problem line below is the report.
    av.logging.set_level(av.logging.PANIC)
    try:
        _decode_videos(root, wanted, report)
    finally:
        av.logging.set_level(previous)


def _decode_videos(
    root: Path, wanted: dict[str, list[tuple[int, float, float]]], report: VerifyReport
) -> None:
    import av

    for rel, episodes in sorted(wanted.items()):
        report.files_checked += 1
        held = tuple(sorted(e for e, _, _ in episodes))
        if not (root / rel).is_file():
            report.problems.append(Problem(rel, "missing", held))
            continue
        try:
            with av.open(str(root / rel)) as container:
                stream = container.streams.video[0]
                for episode, first, last in episodes:
                    for name, ts in (("first", first), ("last", last)):
                        if not _decode_at(container, stream, ts):
                            report.problems.append(
                                Problem(rel, f"no {name} frame at {ts:.3f} s decodes", (episode,))
                            )
                        else:
                            report.videos_decoded += 1
        except Exception as err:  # any decoder failure is this file's corruption
            report.problems.append(Problem(rel, f"undecodable video ({_short(err)})", held))


def _owners(info: dict, rows: list[dict[str, Any]]) -> dict[str, tuple[int, ...]]:
    """Dataset file -> the episodes it holds (data, videos, episode metadata)."""
    owners: dict[str, set[int]] = defaultdict(set)
    keys = [k for k, f in info.get("features", {}).items() if f.get("dtype") == "video"]
    for r in rows:
        ep = int(r["episode_index"])
        owners[
            info["data_path"].format(chunk_index=r["data/chunk_index"], file_index=r["data/file_index"])
        ].add(ep)
        chunk, file_ = r["meta/episodes/chunk_index"], r["meta/episodes/file_index"]
        owners[f"meta/episodes/chunk-{chunk:03d}/file-{file_:03d}.parquet"].add(ep)
        for key in keys:
            if r.get(f"videos/{key}/chunk_index") is not None:
                rel = info["video_path"].format(
                    video_key=key,
                    chunk_index=r[f"videos/{key}/chunk_index"],
                    file_index=r[f"videos/{key}/file_index"],
                )
                owners[rel].add(ep)
    return {k: tuple(sorted(v)) for k, v in owners.items()}


def _check_dataset_metadata(root: Path, report: VerifyReport) -> None:
    """The dataset-level files every save rewrites: the task table and the statistics."""
    for rel, read in (
        ("meta/tasks.parquet", _read_parquet),
        ("meta/stats.json", lambda p: json.loads(p.read_text())),
    ):
        report.files_checked += 1
        try:
            read(root / rel)
        except Exception as err:  # any reader failure is this file's corruption
            report.problems.append(Problem(rel, f"unreadable ({_short(err)})"))


def _check_manifest(root: Path, owners: dict[str, tuple[int, ...]], report: VerifyReport) -> None:
    manifest = read_manifest(root)
    if manifest is None:
        if (root / MANIFEST).exists():
            report.problems.append(Problem(str(MANIFEST), "unreadable checksum manifest"))
        return
    report.checksums = True
    on_disk = {str(p.relative_to(root)) for p in root.rglob("*") if p.is_file()} - {str(MANIFEST)}
    for rel, entry in sorted(manifest.items()):
        if rel not in on_disk:
            report.problems.append(Problem(rel, "missing (listed in the manifest)", owners.get(rel, ())))
            continue
        size, digest = file_digest(root / rel)
        if size != entry["size"] or digest != entry["sha256"]:
            what = f"size {size} != {entry['size']}" if size != entry["size"] else "SHA-256 differs"
            problem = Problem(rel, f"changed since it was saved ({what})", owners.get(rel, ()),
                              interrupted=rel in REWRITTEN_FIRST)  # fmt: skip
            report.problems.append(problem)
    for rel in sorted(on_disk - set(manifest)):
        report.problems.append(
            Problem(
                rel, "not in the checksum manifest (a save cut short?)", owners.get(rel, ()), interrupted=True
            )
        )


def verify_dataset(root: Path | str) -> VerifyReport:
    """Check the dataset at ``root`` (see the module docstring); never raises for a corrupt dataset."""
    root = Path(root)
    report = VerifyReport(root)
    try:
        info = json.loads((root / INFO).read_text())
        report.episodes, report.frames = int(info["total_episodes"]), int(info["total_frames"])
        if not all(isinstance(info.get(k), str) for k in ("data_path", "video_path")):
            raise KeyError("data_path / video_path")
    except (OSError, ValueError, KeyError, TypeError) as err:
        report.problems.append(Problem(str(INFO), f"unusable dataset record ({_short(err)})"))
        return report
    _check_dataset_metadata(root, report)
    rows = _episode_rows(root, report)
    _check_episode_table(rows, info, report)
    _check_data(root, info, rows, report)
    _check_videos(root, info, rows, report)
    _check_manifest(root, _owners(info, rows), report)
    return report


class CorruptDatasetError(DataError):
    """A dataset that :func:`verify_dataset` finds damaged; the message is its first problem."""

    def __init__(self, report: VerifyReport) -> None:
        self.report = report
        more = len(report.problems) - 1
        tail = f" (and {more} more: roboassist dataset verify --root={report.root})" if more else ""
        super().__init__(f"dataset {report.root} is damaged: {report.problems[0].line()}{tail}")


def require_whole(root: Path | str) -> VerifyReport:
    """:func:`verify_dataset`, raising :class:`CorruptDatasetError` on any problem."""
    report = verify_dataset(root)
    if not report.ok:
        raise CorruptDatasetError(report)
    return report
