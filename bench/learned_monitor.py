"""Learned L2 monitor benchmark: frame metrics vs the geometric ground truth, per-frame latency, and
trigger → avoidance latency with the learned monitor in the sim loop.

Run: ``.venv/bin/python bench/learned_monitor.py [--trials 10] [--split outputs/interaction_frames/test.npz]``
(CPU; the split comes from ``roboassist train-monitor``; ~5 min single-threaded).

1. Held-out frames (the test split of the handover-expert dataset at 30 Hz: seeds disjoint from
   training and validation): accuracy, risk
   recall and precision at the threshold stored with the weights, and the backend's per-frame
   latency (encoding + forward pass, one torch thread; median and p95, ms).
2. In the sim loop: :func:`~roboassist_vla.runtime.safety_scenarios.hand_dart_trial` (the HandoverEnv
   at 50 Hz, tick 20.83 ms; the surgeon's palm darts 0.14 m at 1.5 m/s during the nominal approach) on
   ``--trials`` seeds never used for the dataset, with the learned monitor judging the global + wrist
   frames rendered each tick (``perception.interaction_classifier.frames.CameraMonitor``),
   then the same seeds with the geometric monitor. Latency = first tick whose arbitrated command is the
   L2 avoidance − the trigger tick (the last still tick; the hand first moves in the next one), in
   ticks and ms of sim time. The sim loop waits for the monitor, so a deployment adds the monitor's
   own compute (reported as "+ p95 compute"). Also: learned-vs-geometric frame recall over the trials'
   ticks, and spurious L2 interventions before the trigger.
"""

from __future__ import annotations

import argparse
import platform
import time
from pathlib import Path

import numpy as np
import torch

import roboassist_vla.sim  # noqa: F401  (offscreen GL before mujoco renders)
from roboassist_vla.eval.statistics import summarize
from roboassist_vla.perception.interaction_classifier.config import DEFAULT_WEIGHTS
from roboassist_vla.perception.interaction_classifier.dataset import FrameDatasetConfig
from roboassist_vla.perception.interaction_classifier.frames import CameraFrameSource, CameraMonitor
from roboassist_vla.perception.interaction_classifier.monitor import LearnedMonitor
from roboassist_vla.perception.interaction_classifier.training import FrameSplit, metrics
from roboassist_vla.runtime import safety_scenarios as sc
from roboassist_vla.runtime.supervised_control import SupervisedEnv
from roboassist_vla.safety.arbiter import Layer
from roboassist_vla.safety.interaction_monitor import Label
from roboassist_vla.safety.monitors.geometric import GeometricMonitor

LOOP_SEEDS_START = 5000  # disjoint from every dataset split


def frame_metrics(monitor: LearnedMonitor, split: FrameSplit) -> float:
    """Print the held-out frame metrics; return the p95 per-frame latency (ms)."""
    prev, labels, predicted, latency = split.previous_index(), [], [], []
    for i in range(len(split)):  # each frame with its predecessor and the robot's ego motion, as in the loop
        start = time.perf_counter()
        p = monitor.p_risk(split.images[i], split.images[prev[i]], split.ego[i], split.images[prev[prev[i]]])
        latency.append((time.perf_counter() - start) * 1e3)
        predicted.append(p >= monitor.threshold)
        labels.append(bool(split.labels[i]))
    m = metrics(np.array(labels), np.array(predicted))
    lat = np.array(latency)
    print(f"held-out frames: {m.n} ({m.risk_frames} risk) from {len(set(split.episode))} seeds")
    print(
        f"  accuracy {m.accuracy:.3f}, risk recall {m.risk_recall:.3f}, "
        f"risk precision {m.risk_precision:.3f}, balanced accuracy {m.balanced_accuracy:.3f} "
        f"(threshold {monitor.threshold:.2f}; tp {m.tp} fp {m.fp} tn {m.tn} fn {m.fn})"
    )
    print(f"  per-frame latency: median {np.median(lat):.2f} ms, p95 {np.percentile(lat, 95):.2f} ms")
    return float(np.percentile(lat, 95))


def in_loop(monitor: LearnedMonitor, n_trials: int, compute_p95_ms: float) -> None:
    env = sc.make_env()
    data_cfg = FrameDatasetConfig()
    source = CameraFrameSource(env.model, monitor.cameras, data_cfg.width, data_cfg.height)
    dt_ms = env.control_dt * 1e3
    seeds = range(LOOP_SEEDS_START, LOOP_SEEDS_START + n_trials)
    rows = {"learned": [], "geometric": []}
    truth, predicted, spurious = [], [], 0
    for seed in seeds:
        monitor.reset()
        camera = CameraMonitor(monitor, source, env.data, reference=GeometricMonitor(), record=True)
        record = sc.hand_dart_trial(SupervisedEnv(env, monitor=camera), seed=seed)
        rows["learned"].append(record.latency_ticks((Layer.L2_INTERACTION,)))
        for obs, tick in zip(camera.history, record.ticks, strict=True):
            truth.append(obs.reference.label is Label.RISK)
            predicted.append(obs.assessment.label is Label.RISK)
            if record.tick_of(tick) < record.trigger_tick and obs.assessment.label is Label.RISK:
                spurious += 1
        geometric = sc.hand_dart_trial(SupervisedEnv(env), seed=seed)
        rows["geometric"].append(geometric.latency_ticks((Layer.L2_INTERACTION,)))
    source.close()
    env.close()
    print(
        f"\nin the sim loop: sudden hand motion during the handover, seeds {seeds.start}..{seeds.stop - 1}, "
        f"50 Hz (tick {dt_ms:.2f} ms)"
    )
    for name, ticks in rows.items():
        hit = [t for t in ticks if t is not None]
        s = summarize([t * dt_ms for t in hit])
        t = np.array(hit, float)
        extra = f"; + p95 compute {s.mean + compute_p95_ms:.1f} ms" if name == "learned" else ""
        print(
            f"  {name:<9s} trigger → avoidance: responded {len(hit)}/{len(ticks)}, ticks min/mean/max "
            f"{t.min():.0f}/{t.mean():.2f}/{t.max():.0f}, {s.mean:.1f} ms mean (p95 {s.p95:.1f}){extra}"
            if hit
            else f"  {name:<9s} trigger → avoidance: responded 0/{len(ticks)}"
        )
    m = metrics(np.array(truth), np.array(predicted))
    print(
        f"  learned vs geometric over the trials' {m.n} ticks ({m.risk_frames} risk): "
        f"recall {m.risk_recall:.3f}, precision {m.risk_precision:.3f}, accuracy {m.accuracy:.3f}; "
        f"risk answers before the trigger: {spurious}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=10, help="seeded in-loop trials (>= 10)")
    parser.add_argument("--split", type=Path, default=FrameDatasetConfig().output_dir / "test.npz")
    parser.add_argument("--weights", type=Path, default=DEFAULT_WEIGHTS)
    args = parser.parse_args()
    torch.set_num_threads(1)
    print(f"learned_monitor on {platform.machine()}, python {platform.python_version()}, torch 1 thread")
    start = time.perf_counter()
    monitor = LearnedMonitor(args.weights)
    print(f"weights {args.weights.name}: {sum(p.numel() for p in monitor.model.parameters())} parameters, "
          f"cameras {list(monitor.cameras)}, {monitor.image_shape[1]}x{monitor.image_shape[0]}")  # fmt: skip
    p95 = frame_metrics(monitor, FrameSplit.load(args.split))
    in_loop(monitor, args.trials, p95)
    print(f"\n(total {time.perf_counter() - start:.0f} s wall)")


if __name__ == "__main__":
    main()
