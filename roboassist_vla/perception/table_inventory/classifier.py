"""The object classifier: an OpenCV random forest (``cv2.ml.RTrees``) over :mod:`.features`.

Classes are the object classes plus :data:`BACKGROUND` (a blob that is none of them: a part of the
robot the self-filter left, a fragment). Confidence of a prediction: the share of the trees voting
for it. The model is the forest's own OpenCV YAML file, with a JSON card beside it (classes,
features, render size, training seeds, the command that made it). The forest is stored gzipped
(OpenCV's FileStorage reads ``.yml.gz`` itself).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from roboassist_vla.perception.table_inventory.exceptions import InventoryConfigError
from roboassist_vla.perception.table_inventory.features import FEATURE_NAMES

BACKGROUND = "background"
WEIGHTS_DIR = Path(__file__).resolve().parents[1] / "weights"
DEFAULT_MODEL = WEIGHTS_DIR / "table_inventory_rtrees.yml.gz"


def card_path(model: Path) -> Path:
    """The JSON card beside the forest file ``model`` (``x.yml.gz`` -> ``x.json``)."""
    return model.with_name(model.name.split(".")[0] + ".json")


@dataclass
class ForestConfig:
    """Random-forest size: trees, depth, minimum samples per leaf, features tried per split."""

    trees: int = 60
    max_depth: int = 12
    min_samples: int = 3
    active_vars: int = 5
    seed: int = 0


class ObjectClassifier:
    """Class probabilities of blob feature vectors; ``classes[k]`` is label ``k``."""

    def __init__(self, model: cv2.ml.RTrees, classes: tuple[str, ...]) -> None:
        self.model = model
        self.classes = classes
        self.card: dict = {}
        self.trees = int(model.getTermCriteria()[1]) or 1

    @classmethod
    def fit(
        cls, x: np.ndarray, y: list[str], classes: tuple[str, ...], cfg: ForestConfig
    ) -> ObjectClassifier:
        cv2.setRNGSeed(cfg.seed)
        forest = cv2.ml.RTrees_create()
        forest.setMaxDepth(cfg.max_depth)
        forest.setMinSampleCount(cfg.min_samples)
        forest.setActiveVarCount(cfg.active_vars)
        forest.setCalculateVarImportance(False)
        forest.setTermCriteria((cv2.TERM_CRITERIA_MAX_ITER, cfg.trees, 0.0))
        labels = np.array([classes.index(v) for v in y], np.int32)
        forest.train(np.asarray(x, np.float32), cv2.ml.ROW_SAMPLE, labels)
        return cls(forest, classes)

    def probabilities(self, x: np.ndarray) -> np.ndarray:
        """(N, n_classes) vote shares of the rows of ``x`` (N, n_features)."""
        x = np.asarray(x, np.float32).reshape(-1, len(FEATURE_NAMES))
        out = np.zeros((len(x), len(self.classes)), np.float32)
        if len(x) == 0:
            return out
        votes = self.model.getVotes(x, 0)  # first row: the class labels, then one row per sample
        for col, label in enumerate(votes[0]):
            out[:, int(label)] = votes[1:, col]
        return out / np.maximum(out.sum(axis=1, keepdims=True), 1.0)

    def save(self, path: Path, card: dict) -> None:
        path.parent.mkdir(parents=True, exist_ok=True)
        self.model.save(str(path))
        meta = {"classes": list(self.classes), "features": list(FEATURE_NAMES), **card}
        card_path(path).write_text(json.dumps(meta, indent=1) + "\n")

    @classmethod
    def load(cls, path: Path = DEFAULT_MODEL) -> ObjectClassifier:
        card = card_path(path)
        if not path.exists() or not card.exists():
            raise InventoryConfigError(
                "perception.model", str(path), "an existing forest .yml with its .json card"
            )
        meta = json.loads(card.read_text())
        if tuple(meta.get("features", ())) != FEATURE_NAMES:
            raise InventoryConfigError(
                "perception.model", str(path), f"a forest over the features {list(FEATURE_NAMES)}"
            )
        model = cls(cv2.ml.RTrees_load(str(path)), tuple(meta["classes"]))
        model.card = meta
        return model
