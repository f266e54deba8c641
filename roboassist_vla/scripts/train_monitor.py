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


def latency_ms(monitor, split, n: int = 200) -> dict[str, float]:
    """Median and p95 (ms) of the monitor's own per-frame latency over the first ``n`` frames of ``split``."""
    import numpy as np

    from roboassist_vla.safety.interaction_monitor import Frames

    monitor.reset()
    times = []
    for i in range(min(n, len(split))):
        frames = Frames(0.02 * i, dict(zip(split.cameras, split.images[i], strict=True)))
        times.append(monitor.assess(frames, None).latency_s * 1e3)
    return {"median": float(np.median(times)), "p95": float(np.percentile(times, 95)), "frames": len(times)}


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    cfg = parse_config(TrainMonitorConfig, argv, prog="roboassist train-monitor")
    output_dir("dataset.output_dir", cfg.dataset.output_dir)
    output_file("output", cfg.output)
    import torch

    import roboassist_vla.sim  # noqa: F401  (offscreen GL before mujoco renders the dataset)
    from roboassist_vla.perception.interaction_classifier.dataset import generate_split
    from roboassist_vla.perception.interaction_classifier.training import (
        FrameSplit,
        metrics,
        risk_probabilities,
        save_weights,
        train,
        write_report,
    )
    from roboassist_vla.safety.monitors.learned import LearnedMonitor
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
    report = {
        "command": " ".join(["roboassist", "train-monitor", *argv]),
        "weights": cfg.output.name,
        "n_parameters": sum(p.numel() for p in result.model.parameters()),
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
        "latency_ms_per_frame": {**latency, "torch_threads": 1, "cpu": platform.machine()},
        "final_train_loss": sum(result.losses[-50:]) / max(len(result.losses[-50:]), 1),
        "torch": torch.__version__,
    }
    report_path = cfg.output.with_suffix(".json")
    write_report(report_path, report)
    print(
        f"test (held-out seeds): accuracy {test.accuracy:.3f}, risk recall {test.risk_recall:.3f}, "
        f"precision {test.risk_precision:.3f} at threshold {result.threshold:.2f}; "
        f"latency {latency['median']:.2f} ms median, {latency['p95']:.2f} ms p95"
    )
    print(f"weights -> {cfg.output}\nreport  -> {report_path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
