"""A crash-safe recorder of LeRobot v3 datasets.

LeRobot 0.6's writer keeps one Parquet writer (data and episode metadata) and one video file open
across episodes and closes them only in ``finalize()``: a recording killed before that loses every
episode since the dataset was opened, because an unclosed Parquet file has no footer. This
recorder makes each saved episode durable before ``save_episode`` returns: it finalizes the
dataset after the episode and reopens it (``LeRobotDataset.resume``) when the next frame arrives,
so every episode lands in closed files of its own (~0.35 s per episode here). A recording
interrupted by Ctrl-C, an exception or ``kill -9`` keeps all earlier episodes readable and
byte-identical: when the dataset is next opened, the partial episode's temporary frames, its
half-encoded videos (LeRobot's ``tmp*/`` folders in the dataset) and any episode file the metadata
does not list are removed. The video encoder's worker processes die with the recording
(:mod:`roboassist_vla.data.process_guard`), and each save ends by writing the per-file checksums
(:mod:`roboassist_vla.data.manifest`) that ``roboassist dataset verify`` compares.

Per-episode metadata (seed, object, source, success) goes to :mod:`roboassist_vla.data.episode_log`.
"""

from __future__ import annotations

import json
import os
import shutil
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from roboassist_vla.data.episode_log import EpisodeInfo, append_episode_info
from roboassist_vla.data.exceptions import DatasetExistsError, FeatureMismatchError
from roboassist_vla.data.feature_names import has_legacy_names
from roboassist_vla.data.features import Features, feature_mismatch
from roboassist_vla.data.manifest import EPISODE_FILES, MANIFEST, read_manifest, write_manifest
from roboassist_vla.data.process_guard import children_die_with_parent
from roboassist_vla.data.verify import CorruptDatasetError, VerifyReport, referenced_files, verify_dataset

# SVT-AV1 (LeRobot's default video encoder) prints its configuration to stderr for every episode.
os.environ.setdefault("SVT_LOG", "1")


class DatasetRecorder:
    """Appends episodes to one LeRobot dataset at ``root``.

    Args:
        repo_id: dataset name, e.g. ``roboassist/grasp_syringe`` (never pushed anywhere).
        root: local folder of the dataset; must not exist unless ``resume``.
        fps: frames per second of every stream.
        features: from :func:`roboassist_vla.data.features.dataset_features`.
        robot_type: recorded in ``meta/info.json``.
        resume: append to an existing dataset, whose features must equal ``features``.

    Raises:
        DatasetExistsError: ``root`` exists and ``resume`` is False.
        FeatureMismatchError: resuming a dataset with other features (names the first one).
        CorruptDatasetError: resuming a dataset that ``roboassist dataset verify`` finds damaged.
    """

    def __init__(
        self,
        repo_id: str,
        root: Path,
        fps: int,
        features: Features,
        robot_type: str = "unitree_g1_inspire",
        resume: bool = False,
    ) -> None:
        from lerobot.datasets.lerobot_dataset import LeRobotDataset

        self.repo_id = repo_id
        self.root = Path(root)
        self._open_existing = LeRobotDataset.resume
        self._frames_in_episode = 0
        if self.root.exists() and not resume:
            raise DatasetExistsError(self.root)
        children_die_with_parent()
        if self.root.exists():
            self._check_features(features)
            self._remove_partial_episode()
            self._dataset = None  # reopened lazily, on the first frame
        else:
            self.root.parent.mkdir(parents=True, exist_ok=True)
            self._dataset = LeRobotDataset.create(
                repo_id, fps=fps, features=features, root=self.root, robot_type=robot_type,
                use_videos=any(f["dtype"] == "video" for f in features.values()),
            )  # fmt: skip
        self.num_episodes = self._read_total_episodes()

    def _info(self) -> dict[str, Any]:
        """``meta/info.json``, the v3 format's dataset-level record."""
        path = self.root / "meta" / "info.json"
        return json.loads(path.read_text()) if path.is_file() else {}

    def _read_total_episodes(self) -> int:
        return int(self._info().get("total_episodes", 0))

    def _check_features(self, features: Features) -> None:
        existing = self._info().get("features", {})
        mismatch = feature_mismatch(features, existing)
        if mismatch is not None:
            if has_legacy_names({"features": existing}):
                mismatch += f"; bare joint names: run `roboassist dataset upgrade --root={self.root}`"
            raise FeatureMismatchError(self.root, mismatch)

    def _remove_partial_episode(self) -> None:
        """Delete what an interrupted save left: never part of the data, and in the way of a resume.

        Checked first: on a damaged dataset nothing is deleted and the resume is refused, and an
        episode file is deleted only when neither the metadata nor the manifest lists it.
        """
        root = self.root
        shutil.rmtree(root / "images", ignore_errors=True)  # the unsaved episode's frames
        for folder in root.glob("tmp*"):  # tempfile.mkdtemp(dir=root): a video being encoded
            if folder.is_dir():
                shutil.rmtree(folder, ignore_errors=True)
        (root / MANIFEST).with_suffix(".json.tmp").unlink(missing_ok=True)
        report = verify_dataset(root)
        if report.corrupt:  # appending to a damaged dataset would bury the damage under new episodes
            raise CorruptDatasetError(VerifyReport(root, problems=report.corrupt))
        listed = (referenced_files(root) or set()) | set(read_manifest(root) or {})
        for prefix in EPISODE_FILES:
            for path in sorted((root / prefix).rglob("*")):
                if path.is_file() and path.relative_to(root).as_posix() not in listed:
                    path.unlink()  # written by the save that was interrupted, listed by no episode
        write_manifest(root)  # a kill between a save and its manifest leaves that episode unlisted

    def _writer(self) -> Any:
        if self._dataset is None:
            self._dataset = self._open_existing(self.repo_id, root=self.root)
        return self._dataset

    def add_frame(self, frame: Mapping[str, Any], task: str) -> None:
        """Buffer one frame of the current episode (arrays keyed by feature name)."""
        self._writer().add_frame({**frame, "task": task})
        self._frames_in_episode += 1

    def save_episode(self, info: EpisodeInfo) -> int:
        """Write the buffered episode; it is durable on disk when this returns. Returns its index."""
        if self._frames_in_episode == 0:
            raise ValueError("save_episode: no frames were added to this episode")
        import datasets

        dataset = self._writer()
        # LeRobot's SuppressProgressBars turns datasets' bars back on when it exits; they would
        # interleave with the caller's progress bar.
        datasets.disable_progress_bars()
        dataset.save_episode()
        dataset.finalize()
        self._dataset = None
        index = self.num_episodes
        append_episode_info(self.root, index, info)
        write_manifest(self.root)
        self.num_episodes += 1
        self._frames_in_episode = 0
        return index

    def discard_episode(self) -> None:
        """Drop the buffered frames of the current episode (e.g. a failed demonstration)."""
        if self._dataset is not None and self._frames_in_episode:
            self._dataset.clear_episode_buffer()
        self._frames_in_episode = 0

    def close(self) -> None:
        """Discard a partial episode and release the writer; saved episodes are already on disk."""
        self.discard_episode()
        if self._dataset is not None:
            self._dataset.finalize()
            self._dataset = None

    def __enter__(self) -> DatasetRecorder:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
