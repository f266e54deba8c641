"""`roboassist train-monitor`: record the frame dataset (if absent), train the learned L2 monitor, write
its weights and a JSON report (command, seeds, dataset sizes, validation and test metrics, latency).

Example (the committed weights)::

    roboassist train-monitor

``--regenerate=true`` re-records the splits; ``--dataset.output_dir`` says where they live (under
``outputs/`` by default: they are regenerable and large); ``--output`` is the weights file.
"""

from __future__ import annotations

import json
import platform
import sys
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path

from roboassist_vla.perception.interaction_classifier.config import DEFAULT_WEIGHTS, TrainConfig
from roboassist_vla.perception.interaction_classifier.dataset import FrameDatasetConfig
from roboassist_vla.scripts.checks import output_dir, output_file, parse_config

SPLITS = ("train", "val", "test")


@dataclass
class TrainMonitorConfig:
    """The dataset to record or reuse, the optimisation, where the weights go."""

    dataset: FrameDatasetConfig = field(default_factory=FrameDatasetConfig)
    train: TrainConfig = field(default_factory=TrainConfig)
    output: Path = DEFAULT_WEIGHTS
    regenerate: bool = False  # re-record the splits even when their files exist


def latency_ms(monitor, split, n: int = 300) -> dict[str, float]:
    """Median and p95 (ms) of the monitor's encoding + forward pass over the first ``n`` frames of
    ``split`` (each with its predecessor and ego motion)."""
    import time

    import numpy as np

    prev, times = split.previous_index(), []
    for i in range(min(n, len(split))):
        start = time.perf_counter()
        monitor.p_risk(split.images[i], split.images[prev[i]], split.ego[i], split.images[prev[prev[i]]])
        times.append((time.perf_counter() - start) * 1e3)
    return {"median": float(np.median(times)), "p95": float(np.percentile(times, 95)), "frames": len(times)}


def baseline(splits, max_false_alarm: float) -> dict[str, object]:
    """The one-number baseline: mean pixel change of the wrist view, its threshold chosen on val by
    the same rule as the CNN's, metrics on val and test."""
    from dataclasses import asdict

    import numpy as np

    from roboassist_vla.perception.interaction_classifier.training import (
        choose_threshold,
        metrics,
        pixel_change,
    )

    scores = {name: pixel_change(splits[name]) for name in ("val", "test")}
    grid = np.unique(np.round(np.quantile(scores["val"], np.linspace(0.0, 1.0, 401)), 3))
    threshold = choose_threshold(splits["val"].labels, scores["val"], max_false_alarm, grid)
    return {
        "score": "mean |x(t) - x(t - 1 tick)| of the right_wrist view (8-bit units)",
        "threshold": threshold,
        **{name: asdict(metrics(splits[name].labels, s >= threshold)) for name, s in scores.items()},
    }


def git_revision() -> str:
    import subprocess

    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, timeout=10)
        dirty = subprocess.run(["git", "status", "--porcelain"], capture_output=True, text=True, timeout=10)
    except OSError:
        return "unknown"
    return out.stdout.strip() + ("+dirty" if dirty.stdout.strip() else "")


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    cfg = parse_config(TrainMonitorConfig, argv, prog="roboassist train-monitor")
    output_dir("dataset.output_dir", cfg.dataset.output_dir)
    output_file("output", cfg.output)
    import torch

    import roboassist_vla.sim  # noqa: F401  (offscreen GL before mujoco renders the dataset)
    from roboassist_vla.eval.interaction_frames import generate_split
    from roboassist_vla.perception.interaction_classifier.monitor import LearnedMonitor
    from roboassist_vla.perception.interaction_classifier.training import (
        FrameSplit,
        metrics,
        risk_probabilities,
        save_weights,
        train,
        write_report,
    )
    from roboassist_vla.sim.exceptions import ConfigError

    data = cfg.dataset
    splits: dict[str, FrameSplit] = {}
    summaries = {}
    for name in SPLITS:
        path = data.output_dir / f"{name}.npz"
        if cfg.regenerate or not path.exists():
            generate_split(data, name)
        splits[name] = FrameSplit.load(path)
        summaries[name] = json.loads(path.with_suffix(".json").read_text())
        if splits[name].cameras != tuple(data.cameras):
            expected = f"{list(splits[name].cameras)} as in {path} (or --regenerate=true)"
            raise ConfigError("dataset.cameras", list(data.cameras), expected)
        print(f"{name}: {len(splits[name])} frames, {int(splits[name].labels.sum())} risk ({path})")
    result = train(splits["train"], splits["val"], cfg.train)
    size_hw = splits["train"].images.shape[2:4]
    save_weights(cfg.output, result.model, tuple(data.cameras), size_hw, result.threshold)
    p_test = risk_probabilities(result.model, splits["test"])
    test = metrics(splits["test"].labels, p_test >= result.threshold)
    test_at_half = metrics(splits["test"].labels, p_test >= 0.5)
    torch.set_num_threads(1)
    latency = latency_ms(LearnedMonitor(cfg.output), splits["test"])
    base = baseline(splits, cfg.train.max_false_alarm)
    report = {
        "command": " ".join(["roboassist", "train-monitor", *argv]),
        "git_revision": git_revision(),
        "data": "HandoverEnv at 30 Hz, the scripted handover expert under L3 + L2 (geometric monitor "
        "acting), frames rendered each L2 tick through the frames hook, labels = the geometric monitor "
        "on the same state; surgeon motions per seed: eval.interaction_frames",
        "input": "frame change over one tick per camera (pooled), the robot's right-arm velocities "
        "(9, m/s), see model.py",
        "threshold_rule": f"best val risk recall with val false alarms <= {cfg.train.max_false_alarm}",
        "weights": cfg.output.name,
        "n_parameters": sum(p.numel() for p in result.model.parameters()),
        "model": result.model.config(),
        "cameras": list(data.cameras),
        "image_hw": list(size_hw),
        "threshold": result.threshold,
        "best_epoch": result.best_epoch,
        "train_seconds": round(result.seconds, 1),
        "train_config": asdict(cfg.train),
        "seeds": {name: summaries[name]["seeds"] for name in SPLITS},
        "skipped_seeds": {name: summaries[name].get("skipped", {}) for name in SPLITS},
        "frames": {name: {"total": len(s), "risk": int(s.labels.sum())} for name, s in splits.items()},
        "val": asdict(result.val),
        "test": asdict(test),
        "test_at_threshold_0.5": asdict(test_at_half),
        "baseline_pixel_change": base,
        "latency_ms_per_frame": {**latency, "torch_threads": 1, "cpu": platform.machine()},
        "final_train_loss": sum(result.losses[-50:]) / max(len(result.losses[-50:]), 1),
        "torch": torch.__version__,
    }
    report_path = cfg.output.with_suffix(".json")
    write_report(report_path, report)
    print(
        f"test (held-out seeds): false alarms {test.false_alarm_rate:.3f}, "
        f"risk recall {test.risk_recall:.3f}, "
        f"precision {test.risk_precision:.3f} at threshold {result.threshold:.2f}; "
        f"latency {latency['median']:.2f} ms median, {latency['p95']:.2f} ms p95"
    )
    b = base["test"]
    print(f"baseline (wrist pixel change >= {base['threshold']}): test recall {b['risk_recall']:.3f}, "
          f"false alarms {b['false_alarm_rate']:.3f}")  # fmt: skip
    print(f"weights -> {cfg.output}\nreport  -> {report_path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
