"""Train the table inventory's object classifier on the project's own renders of seeded scenes.

Each training scene (:mod:`.inventory_scenes`, seeds from :data:`~.inventory_scenes.TRAIN_SEEDS`)
is rendered from the inventory's cameras at its size; every blob the detector finds gets the label
of the object its pixels show in the segmentation render (or background: robot remnants, fragments
of mixed objects), and its feature vector (:mod:`~roboassist_vla.perception.table_inventory.features`)
joins the training set. The forest and its card (classes, features, render size, seeds, blobs per
class, the command) are written to ``output`` (default: the shipped weights).

Run: ``python -m roboassist_vla.eval.inventory_training [--scenes=400] [--output=PATH]``.
"""

from __future__ import annotations

import sys
import time
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import draccus
import numpy as np

import roboassist_vla.sim  # noqa: F401  (MUJOCO_GL before mujoco is imported)
from roboassist_vla.eval.inventory_scenes import (
    TRAIN_SEEDS,
    BlobLabeller,
    draw_scene,
    render_scene,
    scene_env,
)
from roboassist_vla.perception.table_inventory.blobs import find_blobs
from roboassist_vla.perception.table_inventory.classifier import (
    BACKGROUND,
    DEFAULT_MODEL,
    ForestConfig,
    ObjectClassifier,
)
from roboassist_vla.perception.table_inventory.config import InventoryConfig
from roboassist_vla.perception.table_inventory.features import blob_features
from roboassist_vla.perception.table_inventory.rgbd import RgbdRenderer
from roboassist_vla.perception.table_inventory.self_filter import RobotSelfFilter
from roboassist_vla.runtime.camera_perception import table_map
from roboassist_vla.sim.rendering import RenderConfig
from roboassist_vla.sim.scene.objects import OBJECT_CLASS_NAMES

CLASSES = (*OBJECT_CLASS_NAMES, BACKGROUND)


@dataclass
class InventoryTrainConfig:
    """Training scenes (consecutive seeds from ``first_seed``), the inventory's cameras and size, the
    forest, where the weights go."""

    scenes: int = 400
    first_seed: int = TRAIN_SEEDS.start
    inventory: InventoryConfig = field(default_factory=InventoryConfig)
    forest: ForestConfig = field(default_factory=ForestConfig)
    output: Path = field(default_factory=lambda: DEFAULT_MODEL)


def labelled_blobs(seeds: range, inventory: InventoryConfig) -> tuple[np.ndarray, list[str]]:
    """Feature vectors (N, n_features) and labels of every blob found in the scenes ``seeds``."""
    env = scene_env()
    labeller = BlobLabeller(env)
    robot = RobotSelfFilter(env.model)
    x, y = [], []
    with RgbdRenderer(env.model, RenderConfig(inventory.width, inventory.height)) as renderer:
        for seed in seeds:
            draw_scene(env, seed)
            tables = {t.name: t for t in table_map(env)}
            scene = render_scene(env, renderer, inventory.cameras)
            for blob in find_blobs(
                scene.frames, tuple(tables.values()), lambda p: robot.robot_mask(env.data, p)
            ):
                x.append(blob_features(blob, tables[blob.table].yaw))
                y.append(labeller.label(blob, scene.segmentations))
    env.close()
    return np.stack(x), y


def train(cfg: InventoryTrainConfig, command: str) -> ObjectClassifier:
    """Render, label, fit and save (see the module docstring)."""
    seeds = range(cfg.first_seed, cfg.first_seed + cfg.scenes)
    if seeds.start < TRAIN_SEEDS.start or seeds.stop > TRAIN_SEEDS.stop:
        raise ValueError(f"training seeds {seeds} must lie in {TRAIN_SEEDS} (held-out seeds stay unseen)")
    start = time.perf_counter()
    x, y = labelled_blobs(seeds, cfg.inventory)
    model = ObjectClassifier.fit(x, y, CLASSES, cfg.forest)
    counts = Counter(y)
    train_acc = float(np.mean(np.array(model.classes)[model.probabilities(x).argmax(axis=1)] == np.array(y)))
    card = {
        "command": command,
        "cameras": list(cfg.inventory.cameras),
        "render_size": [cfg.inventory.width, cfg.inventory.height],
        "train_seeds": [seeds.start, seeds.stop],
        "blobs_per_class": {c: counts.get(c, 0) for c in CLASSES},
        "forest": vars(cfg.forest),
        "train_accuracy": round(train_acc, 4),
        "seconds": round(time.perf_counter() - start, 1),
    }
    model.save(cfg.output, card)
    print(f"{len(y)} blobs from {cfg.scenes} scenes, train accuracy {train_acc:.3f}, "
          f"{card['seconds']} s -> {cfg.output}")  # fmt: skip
    return model


def main(argv: list[str] | None = None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    cfg = draccus.parse(InventoryTrainConfig, args=argv)
    train(cfg, " ".join(["python -m roboassist_vla.eval.inventory_training", *argv]))


if __name__ == "__main__":
    main()
