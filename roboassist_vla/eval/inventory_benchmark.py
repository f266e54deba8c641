"""Score the camera table inventory on held-out seeded scenes against MuJoCo's ground truth.

Per scene (:mod:`.inventory_scenes`, seeds from :data:`~.inventory_scenes.EVAL_SEEDS`, disjoint from
training): one inventory update (render the cameras, detect) timed on the wall clock, then matching.
An object counts as *visible* when at least ``min_visible_px`` pixels of it show in the segmentation
renders of the update's frames (an object behind the robot's hand or out of every view cannot be
found). A detection matches the object of its class when it lies on that object's table within
``match_m`` of its centre; the rest are false positives. Reported per class: recall over visible
objects (and over every object on a table), precision, the confusion of each visible object with
what was detected nearest to it (``missed``: nothing within ``match_m``), position error of the
matches (median, p95, m), the share of matches on the right site (table or handover slot), and the
update time (render and detection, ms).

A second set, *start*, scores the deployment's first inventory: its world at the start
(:func:`~.inventory_scenes.start_env`: the deployment's objects in the instrument row, the robot at
its start station) for each object set of ``start_sets`` (together they cover the seven classes) and
``start_scenes`` held-out seeds each, classified among that set as the deployment does
(``inventory.known_objects_only``).
"""

from __future__ import annotations

import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from roboassist_vla.envs.workflow import WorkflowEnv
from roboassist_vla.eval.inventory_scenes import (
    EVAL_SEEDS,
    BlobLabeller,
    draw_scene,
    ground_truth,
    render_scene,
    scene_env,
    start_env,
)
from roboassist_vla.perception.table_inventory.classifier import ObjectClassifier
from roboassist_vla.perception.table_inventory.config import InventoryConfig
from roboassist_vla.perception.table_inventory.inventory import Detection, TableInventory
from roboassist_vla.perception.table_inventory.rgbd import RgbdRenderer
from roboassist_vla.perception.table_inventory.self_filter import RobotSelfFilter
from roboassist_vla.runtime.camera_perception import table_map
from roboassist_vla.sim.rendering import RenderConfig
from roboassist_vla.sim.scene.objects import OBJECT_CLASS_NAMES

MISSED = "missed"


@dataclass
class InventoryBenchConfig:
    """Held-out scenes (consecutive seeds from ``first_seed``), the inventory, the scoring rules."""

    scenes: int = 200
    first_seed: int = EVAL_SEEDS.start
    inventory: InventoryConfig = field(default_factory=InventoryConfig)
    match_m: float = 0.10
    min_visible_px: int = 10
    start_scenes: int = 30  # per object set
    # The deployments' object sets (comma-separated): the demo's pair, the test's cup, and the others.
    start_sets: tuple[str, ...] = (
        "surgical_instrument,gauze", "blue_capped_cup", "bottle,syringe,gauze", "surgical_drape,aluminum_box",
    )  # fmt: skip


@dataclass
class InventoryScores:
    """Counts and samples over all scenes; :meth:`summary` turns them into the reported numbers."""

    visible: Counter = field(default_factory=Counter)
    on_table: Counter = field(default_factory=Counter)
    found_visible: Counter = field(default_factory=Counter)
    found_any: Counter = field(default_factory=Counter)
    detections: Counter = field(default_factory=Counter)
    true_detections: Counter = field(default_factory=Counter)
    right_site: Counter = field(default_factory=Counter)
    confusion: dict[str, Counter] = field(default_factory=lambda: {c: Counter() for c in OBJECT_CLASS_NAMES})
    errors_m: dict[str, list[float]] = field(default_factory=lambda: {c: [] for c in OBJECT_CLASS_NAMES})
    render_ms: list[float] = field(default_factory=list)
    detect_ms: list[float] = field(default_factory=list)

    def summary(self) -> dict:
        per_class = {}
        for c in OBJECT_CLASS_NAMES:
            err = self.errors_m[c]
            per_class[c] = {
                "visible": self.visible[c],
                "recall_visible": _share(self.found_visible[c], self.visible[c]),
                "on_table": self.on_table[c],
                "recall_on_table": _share(self.found_any[c], self.on_table[c]),
                "detections": self.detections[c],
                "precision": _share(self.true_detections[c], self.detections[c]),
                "site_accuracy": _share(self.right_site[c], len(err)),
                "error_median_m": float(np.median(err)) if err else None,
                "error_p95_m": float(np.percentile(err, 95)) if err else None,
                "confusion": dict(self.confusion[c]),
            }
        every = [e for c in OBJECT_CLASS_NAMES for e in self.errors_m[c]]
        total = {
            "recall_visible": _share(sum(self.found_visible.values()), sum(self.visible.values())),
            "recall_on_table": _share(sum(self.found_any.values()), sum(self.on_table.values())),
            "precision": _share(sum(self.true_detections.values()), sum(self.detections.values())),
            "site_accuracy": _share(sum(self.right_site.values()), len(every)),
            "error_median_m": float(np.median(every)) if every else None,
            "error_p95_m": float(np.percentile(every, 95)) if every else None,
        }
        times = {
            f"{k}_ms_{q}": float(np.percentile(v, p))
            for k, v in (("render", self.render_ms), ("detect", self.detect_ms),
                         ("update", np.add(self.render_ms, self.detect_ms)))
            for q, p in (("median", 50), ("p95", 95))
        }  # fmt: skip
        return {"per_class": per_class, "all": total, "time": times}


def _share(k: int, n: int) -> float | None:
    return k / n if n else None


def _score_scene(
    scores: InventoryScores, detections: list[Detection], truth: dict, visible_px: dict[str, int],
    cfg: InventoryBenchConfig,
) -> None:  # fmt: skip
    matched: set[int] = set()
    for name, obj in truth.items():
        if not obj.table:
            continue
        seen = visible_px[name] >= cfg.min_visible_px
        scores.on_table[name] += 1
        scores.visible[name] += seen
        near = [
            (float(np.linalg.norm(d.position - obj.center)), i, d)
            for i, d in enumerate(detections)
            if d.table == obj.table and np.linalg.norm(d.position - obj.center) <= cfg.match_m
        ]
        mine = [t for t in near if t[2].object_class == name]
        if mine:
            err, i, det = min(mine, key=lambda t: t[0])
            matched.add(i)
            scores.found_any[name] += 1
            scores.found_visible[name] += seen
            scores.errors_m[name].append(err)
            scores.right_site[name] += det.site == (obj.slot or obj.table)
        if seen:
            label = (
                mine[0][2].object_class
                if mine
                else (min(near, key=lambda t: t[0])[2].object_class if near else MISSED)
            )
            scores.confusion[name][label] += 1
    for i, d in enumerate(detections):
        scores.detections[d.object_class] += 1
        scores.true_detections[d.object_class] += i in matched


def _score_env(
    env: WorkflowEnv, seeds: range, draw: Callable[[WorkflowEnv, int], object], classifier: ObjectClassifier,
    cfg: InventoryBenchConfig, expected: tuple[str, ...] | None = None,
) -> InventoryScores:  # fmt: skip
    """One inventory update per seed in ``env`` after ``draw(env, seed)``, scored; ``expected``: the
    classes the blobs are classified among (None: all)."""
    labeller = BlobLabeller(env)
    robot = RobotSelfFilter(env.model)
    scores = InventoryScores()
    with RgbdRenderer(env.model, RenderConfig(cfg.inventory.width, cfg.inventory.height)) as renderer:
        for seed in seeds:
            draw(env, seed)
            if seed == seeds.start:  # the first render compiles shaders: not timed
                render_scene(env, renderer, cfg.inventory.cameras)
            tables = table_map(env)
            inventory = TableInventory(classifier, tables, cfg.inventory.min_confidence)
            t0 = time.perf_counter()
            frames = [renderer.frame(env.data, c) for c in cfg.inventory.cameras]
            t1 = time.perf_counter()
            detections = inventory.detect(frames, lambda p: robot.robot_mask(env.data, p), expected)
            t2 = time.perf_counter()
            scores.render_ms.append(1e3 * (t1 - t0))
            scores.detect_ms.append(1e3 * (t2 - t1))
            segmentations = render_scene(env, renderer, cfg.inventory.cameras).segmentations
            _score_scene(
                scores, detections, ground_truth(env, tables), labeller.visible_pixels(segmentations), cfg
            )
    env.close()
    return scores


def _reset(env: WorkflowEnv, seed: int) -> None:
    env.reset(seed=seed)


def run_benchmark(cfg: InventoryBenchConfig) -> dict[str, InventoryScores]:
    """Score ``cfg.scenes`` held-out scenes and the procedures' start scenes (see the module docstring)."""
    seeds = range(cfg.first_seed, cfg.first_seed + max(cfg.scenes, cfg.start_scenes))
    if seeds.start < EVAL_SEEDS.start or seeds.stop > EVAL_SEEDS.stop:
        raise ValueError(f"held-out seeds {seeds} must lie in {EVAL_SEEDS} (disjoint from training)")
    classifier = ObjectClassifier.load(cfg.inventory.model)
    out = {"scenes": _score_env(scene_env(), range(cfg.first_seed, cfg.first_seed + cfg.scenes), draw_scene,
                                classifier, cfg)}  # fmt: skip
    if cfg.start_scenes > 0:
        start = []
        for names in cfg.start_sets:
            objects = tuple(names.split(","))
            env = start_env(objects)
            known = objects if cfg.inventory.known_objects_only else None
            seeds = range(cfg.first_seed, cfg.first_seed + cfg.start_scenes)
            start.append(_score_env(env, seeds, _reset, classifier, cfg, known))
        out["start"] = _merge_scores(start)
    return out


def _merge_scores(parts: list[InventoryScores]) -> InventoryScores:
    total = InventoryScores()
    for s in parts:
        for name in ("visible", "on_table", "found_visible", "found_any", "detections", "true_detections",
                     "right_site"):  # fmt: skip
            getattr(total, name).update(getattr(s, name))
        for c in OBJECT_CLASS_NAMES:
            total.confusion[c].update(s.confusion[c])
            total.errors_m[c] += s.errors_m[c]
        total.render_ms += s.render_ms
        total.detect_ms += s.detect_ms
    return total


def format_table(summary: dict) -> str:
    """The per-class table and the totals as markdown."""
    rows = ["| class | visible | recall (visible) | recall (on table) | precision | site | err median (m) | "
            "err p95 (m) | confusion |", "|---|---|---|---|---|---|---|---|---|"]  # fmt: skip

    def f(v: float | None, nd: int = 3) -> str:
        return "-" if v is None else f"{v:.{nd}f}"

    for c, s in summary["per_class"].items():
        conf = ", ".join(f"{k} {v}" for k, v in sorted(s["confusion"].items(), key=lambda kv: -kv[1]))
        rows.append(f"| {c} | {s['visible']} | {f(s['recall_visible'])} | {f(s['recall_on_table'])} | "
                    f"{f(s['precision'])} | {f(s['site_accuracy'])} | {f(s['error_median_m'])} | "
                    f"{f(s['error_p95_m'])} | {conf} |")  # fmt: skip
    a = summary["all"]
    rows.append(f"| **all** | | {f(a['recall_visible'])} | {f(a['recall_on_table'])} | "
                f"{f(a['precision'])} | {f(a['site_accuracy'])} | {f(a['error_median_m'])} | "
                f"{f(a['error_p95_m'])} | |")  # fmt: skip
    t = summary["time"]
    rows.append("")
    rows.append(f"update {t['update_ms_median']:.1f} ms median, {t['update_ms_p95']:.1f} ms p95 "
                f"(render {t['render_ms_median']:.1f} / {t['render_ms_p95']:.1f}, detect "
                f"{t['detect_ms_median']:.1f} / {t['detect_ms_p95']:.1f})")  # fmt: skip
    return "\n".join(rows)
