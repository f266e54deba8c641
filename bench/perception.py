"""Camera table inventory benchmark: detection, class confusion, position error and update time on
held-out seeded scenes (``roboassist_vla.eval.inventory_benchmark``).

Run: ``.venv/bin/python bench/perception.py [--bench.scenes=200] [--bench.inventory.model=PATH]
[--bench.inventory.width=W --bench.inventory.height=H]`` (a model trained at that size:
``python -m roboassist_vla.eval.inventory_training``). Training seeds
(``eval.inventory_scenes.TRAIN_SEEDS``) and these held-out seeds are disjoint. One thread: llvmpipe,
OpenCV and the BLAS run single-threaded, so the update time is what one core pays. Prints the table
and writes it with the raw numbers to ``outputs/bench/perception.json``.
"""

from __future__ import annotations

import os

# Before numpy, OpenCV and Mesa load: one thread each (the update time on one core).
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "LP_NUM_THREADS"):
    os.environ[_var] = "1"

import json  # noqa: E402
from dataclasses import asdict, dataclass, field  # noqa: E402
from pathlib import Path  # noqa: E402

import cv2  # noqa: E402
import draccus  # noqa: E402

import roboassist_vla.sim  # noqa: E402, F401  (MUJOCO_GL before mujoco is imported)
from roboassist_vla.eval.inventory_benchmark import (  # noqa: E402
    InventoryBenchConfig,
    format_table,
    run_benchmark,
)


@dataclass
class PerceptionBenchConfig:
    bench: InventoryBenchConfig = field(default_factory=InventoryBenchConfig)
    output: Path = Path("outputs/bench/perception.json")


def main() -> None:
    cfg = draccus.parse(PerceptionBenchConfig)
    cv2.setNumThreads(1)
    b = cfg.bench
    print(f"cameras {list(b.inventory.cameras)} at {b.inventory.width}x{b.inventory.height}, match within "
          f"{b.match_m} m, visible >= {b.min_visible_px} px")  # fmt: skip
    titles = {
        "scenes": f"seeded scenes, held-out seeds {b.first_seed}..{b.first_seed + b.scenes - 1}",
        "start": f"deployment start (object sets {list(b.start_sets)} in the instrument row), seeds "
                 f"{b.first_seed}..{b.first_seed + b.start_scenes - 1} per set",
    }  # fmt: skip
    report = {"config": json.loads(json.dumps(asdict(b), default=str))}
    for name, scores in run_benchmark(b).items():
        summary = scores.summary()
        table = format_table(summary)
        print(f"\n## {titles[name]}\n{table}")
        report[name] = {**summary, "table": table}
    cfg.output.parent.mkdir(parents=True, exist_ok=True)
    cfg.output.write_text(json.dumps(report, indent=1) + "\n")
    print(f"-> {cfg.output}")


if __name__ == "__main__":
    main()
