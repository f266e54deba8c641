"""Record the learned L2 monitor's frame dataset (:mod:`roboassist_vla.perception.interaction_classifier.
dataset`): the handover expert's episodes at 30 Hz, labelled by the geometric monitor.

Each episode is :func:`~roboassist_vla.runtime.handover_episode.run_handover_episode` — the scripted
handover expert under L3 + L2 with the *geometric* monitor acting, the same loop, rate (30 Hz) and
classes as the benchmark ``bench/handover_monitor.py`` — with the surgeon's hand motion drawn from
the episode seed (:func:`sample_episode`): one of
:data:`~roboassist_vla.runtime.hazards.TRAINING_MOTIONS` (the benchmark's flinch, dart and sudden
reach; the hand withdrawing; a slow adjustment; none) at a random moment, the hand going back to the
receiving pose or not. The robot's own approach, release, retract and L2 avoidance are in every
episode. The object class cycles over the five one-hand classes with the seed.

On every L2 tick the episode renders the global + right-wrist cameras from the same ``MjData`` the
geometric monitor judges (the frames hook, through :class:`RecordingTap`), so each frame carries the
ground-truth label of that instant and the robot's own arm velocity
(:func:`~roboassist_vla.perception.interaction_classifier.model.ego_motion`). Splits, seeds and the
stored layout: :mod:`~roboassist_vla.perception.interaction_classifier.dataset`.
"""

from __future__ import annotations

import multiprocessing as mp
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from tqdm import tqdm

import roboassist_vla.sim  # noqa: F401  (offscreen GL before mujoco)
from roboassist_vla.envs.in_hand import IN_HAND_CLASSES
from roboassist_vla.perception.interaction_classifier.dataset import Episode, FrameDatasetConfig, save_split
from roboassist_vla.perception.interaction_classifier.model import ego_motion
from roboassist_vla.runtime.handover_episode import HandoverEpisodeConfig, run_handover_episode
from roboassist_vla.runtime.hazards import draw_hazard
from roboassist_vla.safety.interaction_monitor import (
    Assessment,
    Frames,
    InteractionMonitor,
    InteractionState,
    Label,
)
from roboassist_vla.sim.exceptions import SimError

MOTION_PROBABILITIES = {"flinch": 0.2, "dart": 0.2, "sudden_reach": 0.2, "withdraw": 0.15,
                        "adjust": 0.15, "none": 0.1}  # fmt: skip


@dataclass(frozen=True)
class EpisodeDraw:
    """What episode ``seed`` is: its object class, surgeon motion kind and the episode's settings."""

    seed: int
    kind: str
    config: HandoverEpisodeConfig


def sample_episode(
    seed: int, classes: Sequence[str] | None = None, window_s: tuple[float, float] = (0.3, 6.0)
) -> EpisodeDraw:
    """Episode ``seed``'s draw (deterministic): class ``classes[seed % n]``, the motion kind, its moment
    (uniform in ``window_s`` after the handover's first tick), whether the hand goes back."""
    classes = tuple(classes or IN_HAND_CLASSES)
    rng = np.random.default_rng([seed, 0x4C32])  # its own stream: the env's reset uses ``seed`` itself
    kinds = tuple(MOTION_PROBABILITIES)
    kind = kinds[int(rng.choice(len(kinds), p=list(MOTION_PROBABILITIES.values())))]
    delay = float(rng.uniform(*window_s))
    returns = bool(rng.random() < 0.7)
    base = HandoverEpisodeConfig(seed=seed, object_class=classes[seed % len(classes)], monitor="geometric",
                                 timeout_s=16.0)  # fmt: skip
    if kind == "none":
        return EpisodeDraw(seed, kind, replace(base, hazard_delay_s=base.timeout_s + 1.0))
    return EpisodeDraw(seed, kind, replace(base, hazard_delay_s=delay, **draw_hazard(kind, rng, returns)))


class _Recording(InteractionMonitor):
    """The acting monitor, unchanged, with each call's frames, ego motion and answer kept."""

    def __init__(self, inner: InteractionMonitor, cameras: tuple[str, ...]) -> None:
        self.inner, self.cameras = inner, cameras
        self.name = inner.name
        self.images: list[np.ndarray] = []
        self.ego: list[np.ndarray] = []
        self.labels: list[bool] = []
        self.states: list[InteractionState] = []

    def assess(self, frames: Frames | None, state: InteractionState | None) -> Assessment:
        answer = self.inner.assess(frames, state)
        assert frames is not None  # the tap's frames hook renders on every L2 tick
        self.images.append(np.stack([frames.images[c] for c in self.cameras]))
        self.ego.append(ego_motion(state))
        self.labels.append(answer.label is Label.RISK)
        self.states.append(state)
        return answer


class RecordingTap:
    """A :class:`~roboassist_vla.runtime.handover_episode.MonitorTap` that records the episode."""

    def __init__(self, cameras: Sequence[str], size_hw: tuple[int, int]) -> None:
        self.cameras, self.size_hw = tuple(cameras), size_hw
        self.recording: _Recording | None = None

    def wrap(self, monitor: InteractionMonitor) -> InteractionMonitor:
        self.recording = _Recording(monitor, self.cameras)
        return self.recording


def record_episode(
    seed: int, cameras: Sequence[str], size_hw: tuple[int, int], keep_states: bool = False
) -> Episode:
    """Run and record episode ``seed`` (see the module docstring); ``keep_states``: with each tick's
    :class:`InteractionState`."""
    draw = sample_episode(seed)
    tap = RecordingTap(cameras, size_hw)
    report = run_handover_episode(draw.config, tap=tap)
    rec = tap.recording
    assert rec is not None and rec.images, f"seed {seed}: no L2 tick recorded"
    labels = np.array(rec.labels, dtype=np.int8)
    return Episode(seed, draw.kind, draw.config.object_class, np.stack(rec.images), np.stack(rec.ego),
                   labels, report.dart_trigger_tick, report.delivered,
                   tuple(rec.states) if keep_states else ())  # fmt: skip


_SETTINGS: tuple[tuple[str, ...], tuple[int, int]] | None = None


def _init_worker(cameras: Sequence[str], size_hw: tuple[int, int]) -> None:
    global _SETTINGS
    _SETTINGS = (tuple(cameras), size_hw)


def _record(seed: int) -> Episode | str:
    """The episode, or the one-line reason the env could not start it (e.g. the in-hand start failed)."""
    assert _SETTINGS is not None
    try:
        return record_episode(seed, *_SETTINGS)
    except SimError as err:  # a reset the env refuses is skipped, and reported in the summary
        return f"{type(err).__name__}: {err}"


def generate_split(cfg: FrameDatasetConfig, split: str) -> Path:
    """Record every episode of ``split`` into ``<output_dir>/<split>.npz`` (+ a JSON summary)."""
    seeds = cfg.split_seeds(split)
    init = (cfg.cameras, (cfg.height, cfg.width))
    desc = f"{split} episodes"
    if cfg.workers > 1:
        # spawn: each worker builds its own envs and GL contexts (neither survives a fork).
        with mp.get_context("spawn").Pool(cfg.workers, _init_worker, init) as pool:
            results = list(tqdm(pool.imap(_record, seeds), total=len(seeds), desc=desc))
    else:
        _init_worker(*init)
        results = [_record(s) for s in tqdm(seeds, desc=desc)]
    episodes = [r for r in results if isinstance(r, Episode)]
    skipped = {s: r for s, r in zip(seeds, results, strict=True) if isinstance(r, str)}
    if not episodes:
        raise RuntimeError(f"no {split} episode could be recorded: {next(iter(skipped.values()), '')}")
    path = cfg.output_dir / f"{split}.npz"
    return save_split(path, episodes, cfg.cameras, split, seeds, skipped)
