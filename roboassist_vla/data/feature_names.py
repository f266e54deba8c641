"""Datasets recorded before the LeRobot motor names: their bare ``observation.state`` / ``action``
element names (``right_elbow_joint``, ``right_hand_index_proximal_joint``) renamed in place to the
motor names (``right_elbow_joint.pos``, ``right_hand_index.pos``; see :mod:`roboassist_vla.envs.layout`).

Only ``meta/info.json``'s ``names`` lists change; the data, videos and statistics are keyed by
feature, not by element, so they stay byte-identical. The manifest is rewritten afterwards so that
``roboassist dataset verify`` accepts the new ``info.json``.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from roboassist_vla.data.exceptions import DataError
from roboassist_vla.data.manifest import MANIFEST, write_manifest
from roboassist_vla.envs.layout import POSITION_SUFFIX, VELOCITY_SUFFIX, ActionLayout

VECTOR_FEATURES = ("observation.state", "action")


def has_legacy_names(info: dict) -> bool:
    """True when a vector feature of ``info`` (a dataset's ``meta/info.json``) names an element
    without LeRobot's ``.pos`` / ``.vel`` suffix."""
    for key in VECTOR_FEATURES:
        names = info.get("features", {}).get(key, {}).get("names") or []
        if any(not n.endswith((POSITION_SUFFIX, VELOCITY_SUFFIX)) for n in names):
            return True
    return False


def _legacy_renames() -> dict[tuple[str, ...], tuple[str, ...]]:
    """Every layout's bare state and action names -> its motor names."""
    renames: dict[tuple[str, ...], tuple[str, ...]] = {}
    for arms in ("right", "left", "both"):
        for base in (False, True):
            layout = ActionLayout(arms, base=base)
            renames[layout.state_names()] = layout.state_features()
            renames[layout.action_names()] = layout.action_features()
    return renames


def upgrade_feature_names(root: Path) -> bool:
    """Rename the dataset at ``root`` to the motor names; returns False when it already has them."""
    root = Path(root)
    path = root / "meta" / "info.json"
    info = json.loads(path.read_text())
    if not has_legacy_names(info):
        return False
    renames = _legacy_renames()
    for key in VECTOR_FEATURES:
        spec = info["features"].get(key)
        if spec is not None and spec.get("names"):
            old = tuple(spec["names"])
            if old not in renames:
                raise DataError(
                    f"dataset {root}: {key} names {list(old)[:3]}... are no layout of envs/layout.py"
                )
            spec["names"] = list(renames[old])
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(info, indent=4))
    os.replace(tmp, path)  # atomic: an interrupted upgrade leaves the old or the new file, whole
    if (root / MANIFEST).is_file():
        write_manifest(root)
    return True
