"""The table inventory: RGB-D frames -> the objects on each table top (class, position, slot).

One update: every frame's pixels over a known table top, off the robot, become blobs
(:mod:`.blobs`); each blob's shape and colour features (:mod:`.features`) go through the trained
classifier (:mod:`.classifier`); a blob whose best class is not background and whose vote share
reaches ``min_confidence`` is a detection. The scenes hold at most one object of each class, so the
most confident blob of a class (the largest among equals) is its detection, and the other blobs of
that class that fit with it inside the class's size (the union's footprint diagonal within twice its
footprint radius, plus :data:`MERGE_SLACK_M`) are its fragments (an instrument a finger cuts in two,
a box whose sides a far camera sees apart); what is left of a class elsewhere is dropped as a
duplicate.

Position: the centre of the footprint's bounding box (xy) at half the blob's top height above the
table (z): a resting object's centre, since the camera sees its top and near sides, not its
bottom. World frame, m.
"""

from __future__ import annotations

from collections.abc import Collection, Sequence
from dataclasses import dataclass

import numpy as np

from roboassist_vla.perception.table_inventory.blobs import Blob, RobotMask, find_blobs
from roboassist_vla.perception.table_inventory.classifier import BACKGROUND, ObjectClassifier
from roboassist_vla.perception.table_inventory.features import blob_features
from roboassist_vla.perception.table_inventory.rgbd import RgbdFrame
from roboassist_vla.perception.table_inventory.table_map import TableTop
from roboassist_vla.sim.scene.objects import object_class

MIN_CONFIDENCE = 0.4
MERGE_SLACK_M = 0.02


@dataclass(frozen=True)
class Detection:
    """One object seen on ``table``: class, centre (3,) m, slot of the table (None: a plain table),
    the classifier's vote share and the number of points behind it."""

    object_class: str
    table: str
    slot: str | None
    position: np.ndarray
    confidence: float
    points: int

    @property
    def site(self) -> str:
        """The planner's site: the slot on a table with slots, else the table."""
        return self.slot or self.table


def blob_position(blob: Blob, table: TableTop) -> np.ndarray:
    """(3,) world centre of a resting object from its blob (see the module docstring)."""
    lo, hi = np.percentile(blob.points[:, :2], [2, 98], axis=0)
    top = float(np.percentile(blob.heights, 98))
    return np.array([*((lo + hi) / 2.0), table.top_z + 0.5 * top])


def _diagonal(points: np.ndarray) -> float:
    lo, hi = np.percentile(points[:, :2], [2, 98], axis=0)
    return float(np.linalg.norm(hi - lo))


def _merged(blobs: Sequence[Blob]) -> Blob:
    if len(blobs) == 1:
        return blobs[0]
    cat = [
        np.concatenate([getattr(b, f) for b in blobs])
        for f in ("points", "heights", "colours", "pixel_m", "source")
    ]
    return Blob(blobs[0].table, *cat)


class TableInventory:
    """Detections on ``tables`` from RGB-D frames with ``classifier`` (see the module docstring)."""

    def __init__(
        self, classifier: ObjectClassifier, tables: Sequence[TableTop], min_confidence: float = MIN_CONFIDENCE
    ) -> None:
        self.classifier = classifier
        self.tables = {t.name: t for t in tables}
        self.min_confidence = min_confidence

    def classify(self, blobs: Sequence[Blob]) -> np.ndarray:
        """(N, n_classes) class vote shares of ``blobs``."""
        if not blobs:
            return np.zeros((0, len(self.classifier.classes)), np.float32)
        x = np.stack([blob_features(b, self.tables[b.table].yaw) for b in blobs])
        return self.classifier.probabilities(x)

    def detect(
        self, frames: Sequence[RgbdFrame], robot_mask: RobotMask | None = None,
        expected: Collection[str] | None = None,
    ) -> list[Detection]:  # fmt: skip
        """The objects ``frames`` show on the tables (``robot_mask``: the self-filter's test).
        ``expected``: the classes known to be in the room (the procedure's prepared items); a blob is
        then classified among them and background only (None: among all classes)."""
        blobs = find_blobs(frames, tuple(self.tables.values()), robot_mask)
        probs = self.classify(blobs)
        classes = self.classifier.classes
        if expected is not None:
            probs[:, [c not in expected and c != BACKGROUND for c in classes]] = 0.0
        best = probs.argmax(axis=1) if len(blobs) else np.zeros(0, int)
        out = []
        for k, name in enumerate(classes):
            if name == BACKGROUND:
                continue
            mine = [i for i in np.flatnonzero(best == k) if probs[i, k] >= self.min_confidence]
            if not mine:
                continue
            mine.sort(key=lambda i: (-probs[i, k], -len(blobs[i].points)))
            top = mine[0]
            table = self.tables[blobs[top].table]
            size = 2.0 * object_class(name).footprint_radius + MERGE_SLACK_M
            blob = blobs[top]
            for i in mine[1:]:
                if blobs[i].table == table.name:
                    union = _merged([blob, blobs[i]])
                    if _diagonal(union.points) <= size:
                        blob = union
            position = blob_position(blob, table)
            out.append(
                Detection(
                    name,
                    table.name,
                    table.slot_of(position[:2]),
                    position,
                    float(probs[top, k]),
                    len(blob.points),
                )
            )
        return out
