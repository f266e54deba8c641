"""Frame dataset for the learned L2 monitor: seeded handover episodes, labelled by the geometric monitor.

Each episode is :func:`~roboassist_vla.runtime.safety_scenarios.hand_dart_trial` (the HandoverEnv at
50 Hz: the surgeon turns and holds the right hand out, the robot's hand approaches it under the full
supervised loop with the *geometric* L2 backend, then the surgeon's forearm and hand move) with the
surgeon's motion drawn from the episode seed, one of three kinds (:data:`MOTIONS`):

* ``receiving`` — a small, slow adjustment of the receiving hand (≤ 6 cm at 0.1–0.5 m/s);
* ``sudden`` — a dart towards the robot's hand (5–16 cm at 1.0–2.5 m/s), the paper's hazard;
* ``reach_into_path`` — a longer reach past the handover point into the robot's arm (15–30 cm at
  0.5–2.0 m/s).

While the handover runs, every control tick the cameras (global + right wrist) are rendered from the
same ``MjData`` the geometric monitor judges (:class:`~.frames.CameraMonitor`), so each frame carries
the ground-truth label of that instant. Since the monitor is in the loop, the frames also show the
robot's own avoidance and resumption. Splits are by seed: train, val and test seeds are disjoint, so
a test episode's scene randomisation and motion were never seen in training.

Stored per split as one ``.npz``: ``images`` (N, n_cameras, H, W, 3) uint8, ``labels`` (N,) (1 = risk),
``episode`` (N,) the seed, ``tick`` (N,) the control tick within the episode.
"""

from __future__ import annotations

import atexit
import json
import multiprocessing as mp
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
from tqdm import tqdm

from roboassist_vla.paths import outputs_root
from roboassist_vla.perception.interaction_classifier import DEFAULT_CAMERAS

MOTIONS = ("receiving", "sudden", "reach_into_path")
MOTION_PROBABILITIES = (0.3, 0.45, 0.25)


@dataclass(frozen=True)
class SurgeonMotion:
    """One episode's surgeon motion: ``dart`` (m; towards the robot's hand, sideways, up, as in
    :func:`~roboassist_vla.runtime.safety_scenarios.hand_dart_trial`), ``speed_mps``, and the tick
    of the handover approach at which it starts."""

    kind: str
    dart: tuple[float, float, float]
    speed_mps: float
    start_tick: int


def sample_motion(seed: int) -> SurgeonMotion:
    """The surgeon motion of episode ``seed`` (deterministic)."""
    rng = np.random.default_rng([seed, 0x4C32])  # its own stream: the env's reset uses ``seed`` itself
    kind = MOTIONS[int(rng.choice(len(MOTIONS), p=MOTION_PROBABILITIES))]
    if kind == "receiving":
        dart, speed = rng.uniform([-0.02, -0.04, -0.03], [0.05, 0.04, 0.03]), rng.uniform(0.1, 0.5)
    elif kind == "sudden":
        dart, speed = rng.uniform([0.05, -0.10, -0.04], [0.14, 0.10, 0.08]), rng.uniform(1.0, 2.5)
    else:
        dart, speed = rng.uniform([0.15, -0.12, -0.05], [0.30, 0.12, 0.05]), rng.uniform(0.5, 2.0)
    return SurgeonMotion(kind, tuple(float(x) for x in dart), float(speed), int(rng.integers(20, 61)))


@dataclass
class FrameDatasetConfig:
    """Which seeds make each split, and how frames are rendered (pixels, cameras)."""

    train_seeds: tuple[int, int] = (0, 96)  # [start, stop) of the seed range
    val_seeds: tuple[int, int] = (1000, 1016)
    test_seeds: tuple[int, int] = (2000, 2024)
    width: int = 64
    height: int = 64
    cameras: tuple[str, ...] = DEFAULT_CAMERAS
    ticks_after_motion: int = 45  # handover ticks recorded after the motion starts (avoid, settle, resume)
    workers: int = 2
    output_dir: Path = field(default_factory=lambda: outputs_root() / "interaction_frames")

    def split_seeds(self, split: str) -> list[int]:
        start, stop = {"train": self.train_seeds, "val": self.val_seeds, "test": self.test_seeds}[split]
        return list(range(start, stop))


@dataclass
class Episode:
    seed: int
    motion: SurgeonMotion
    images: np.ndarray  # (T, n_cameras, H, W, 3) uint8
    labels: np.ndarray  # (T,) int8, 1 = risk (geometric)
    trigger_index: int  # frame index of the motion's trigger tick (the last still one)


class EpisodeRecorder:
    """One HandoverEnv + offscreen renderer per process; :meth:`run` records one seeded episode."""

    def __init__(self, cameras: Sequence[str], width: int, height: int) -> None:
        from roboassist_vla.perception.interaction_classifier.frames import CameraFrameSource
        from roboassist_vla.runtime import safety_scenarios as sc

        self.env = sc.make_env()
        self.source = CameraFrameSource(self.env.model, cameras, width, height)

    def run(self, seed: int, ticks_after_motion: int = 45, monitor=None):
        """Record episode ``seed`` with ``monitor`` (an L2 backend on frames; default: the geometric
        one) in the loop. Returns the :class:`Episode` (frames labelled by the geometric monitor on the
        state each was rendered from, whoever was in the loop), the backend's answers, and the
        scenario's :class:`~roboassist_vla.runtime.safety_scenarios.DartRecord`."""
        from roboassist_vla.perception.interaction_classifier.frames import CameraMonitor
        from roboassist_vla.runtime import safety_scenarios as sc
        from roboassist_vla.runtime.supervised_control import SupervisedEnv
        from roboassist_vla.safety.interaction_monitor import Label
        from roboassist_vla.safety.monitors.geometric import GeometricMonitor

        motion = sample_motion(seed)
        geometric = GeometricMonitor()
        camera = CameraMonitor(monitor or geometric, self.source, self.env.data, geometric, record=True)
        sup = SupervisedEnv(self.env, monitor=camera)
        record = sc.hand_dart_trial(
            sup, seed=seed, approach_ticks=motion.start_tick,
            n_ticks=motion.start_tick + ticks_after_motion, dart=motion.dart, speed_mps=motion.speed_mps,
        )  # fmt: skip
        history = camera.history or []
        images = np.stack([np.stack([o.frames.images[c] for c in self.source.cameras]) for o in history])
        labels = np.array([o.reference.label is Label.RISK for o in history], dtype=np.int8)
        trigger = next(i for i, t in enumerate(record.ticks) if record.tick_of(t) == record.trigger_tick)
        answers = [o.assessment for o in history]
        return Episode(seed, motion, images, labels, trigger), answers, record

    def close(self) -> None:
        self.source.close()
        self.env.close()


_WORKER: EpisodeRecorder | None = None


def _init_worker(cameras: Sequence[str], width: int, height: int) -> None:
    global _WORKER
    import roboassist_vla.sim  # noqa: F401  (offscreen GL before mujoco)

    _WORKER = EpisodeRecorder(cameras, width, height)
    atexit.register(_WORKER.close)  # free the GL context before interpreter teardown


def _record(args: tuple[int, int]) -> Episode | str:
    """The episode, or the one-line reason the env could not start it (e.g. the in-hand start failed)."""
    from roboassist_vla.sim.exceptions import SimError

    seed, ticks_after = args
    assert _WORKER is not None
    try:
        return _WORKER.run(seed, ticks_after)[0]
    except SimError as err:  # a reset the env refuses is skipped, and reported in the summary
        return f"{type(err).__name__}: {err}"


def generate_split(cfg: FrameDatasetConfig, split: str) -> Path:
    """Record every episode of ``split`` into ``<output_dir>/<split>.npz`` (+ a JSON summary)."""
    seeds = cfg.split_seeds(split)
    jobs = [(s, cfg.ticks_after_motion) for s in seeds]
    init = (cfg.cameras, cfg.width, cfg.height)
    desc = f"{split} episodes"
    if cfg.workers > 1:
        # spawn: each worker builds its own env and GL context (neither survives a fork).
        with mp.get_context("spawn").Pool(cfg.workers, _init_worker, init) as pool:
            results = list(tqdm(pool.imap(_record, jobs), total=len(jobs), desc=desc))
    else:
        _init_worker(*init)
        results = [_record(j) for j in tqdm(jobs, desc=desc)]
    episodes = [r for r in results if isinstance(r, Episode)]
    skipped = {s: r for s, r in zip(seeds, results, strict=True) if isinstance(r, str)}
    if not episodes:
        raise RuntimeError(f"no {split} episode could be recorded: {next(iter(skipped.values()), '')}")
    cfg.output_dir.mkdir(parents=True, exist_ok=True)
    path = cfg.output_dir / f"{split}.npz"
    np.savez(
        path,
        images=np.concatenate([e.images for e in episodes]),
        labels=np.concatenate([e.labels for e in episodes]),
        episode=np.concatenate([np.full(len(e.labels), e.seed, np.int32) for e in episodes]),
        tick=np.concatenate([np.arange(len(e.labels), dtype=np.int32) for e in episodes]),
        cameras=np.array(cfg.cameras),
    )
    summary = {
        "split": split,
        "seeds": seeds,
        "frames": int(sum(len(e.labels) for e in episodes)),
        "risk_frames": int(sum(int(e.labels.sum()) for e in episodes)),
        "skipped": skipped,
        "motions": {e.seed: asdict(e.motion) for e in episodes},
    }
    path.with_suffix(".json").write_text(json.dumps(summary, indent=1))
    return path
