"""`roboassist build-corpus`: record every dataset of a recipe (``datasets/*.yaml``).

    roboassist build-corpus --recipe=datasets/small.yaml --root=outputs/datasets/small

Each recipe entry is one `roboassist record` run into ``<root>/roboassist/<dataset>``. The whole
recipe, and the availability of every skill's expert, is checked before anything is recorded.
``--resume=true`` continues an interrupted build (seeds already recorded are skipped); entries that
share a dataset (e.g. ``place`` with two held objects) append to it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

from roboassist_vla.data.collection import RecordingSummary, dataset_root, expert_class, record
from roboassist_vla.data.exceptions import DataError
from roboassist_vla.data.recipes import load_recipe
from roboassist_vla.paths import outputs_root
from roboassist_vla.scripts.checks import input_file, output_dir, parse_config
from roboassist_vla.scripts.record import INTERRUPTED_EXIT, report


@dataclass
class BuildCorpusConfig:
    # the recipe YAML
    recipe: Path = Path("datasets/small.yaml")
    # collection root: datasets go to <root>/roboassist/<dataset>
    root: Path = field(default_factory=lambda: outputs_root() / "datasets")
    # continue into existing datasets (skipping recorded seeds) instead of refusing them
    resume: bool = False
    # record only these skills of the recipe (default: all)
    skills: list[str] | None = None
    progress: bool = True


def build_corpus(cfg: BuildCorpusConfig) -> list[RecordingSummary]:
    """Record every dataset of the recipe in order; stops at the first interrupted one."""
    recipe = load_recipe(cfg.recipe)
    runs = [c for c in recipe.datasets if cfg.skills is None or c.skill in cfg.skills]
    if not runs:
        raise DataError(f"recipe {cfg.recipe}: no dataset of skills {cfg.skills}")
    for skill in dict.fromkeys(c.skill for c in runs):
        expert_class(skill)  # all experts must exist before hours of recording start
    summaries: list[RecordingSummary] = []
    written: set[Path] = set()
    for run in runs:
        run = replace(run, root=cfg.root, progress=cfg.progress)
        run = replace(run, resume=cfg.resume or dataset_root(run) in written)
        summary = record(run)
        summaries.append(summary)
        written.add(summary.root)
        if summary.interrupted:
            break
    return summaries


def main(argv: Sequence[str] | None = None) -> int:
    cfg = parse_config(BuildCorpusConfig, argv, prog="roboassist build-corpus")
    input_file("recipe", cfg.recipe, text=True)
    output_dir("root", cfg.root)
    summaries = build_corpus(cfg)
    for summary in summaries:
        status = report("build-corpus", summary)
        if status == INTERRUPTED_EXIT:
            return status
    saved = sum(s.saved for s in summaries)
    attempted = sum(s.attempted for s in summaries)
    wall = sum(s.wall_seconds for s in summaries)
    print(f"corpus {cfg.recipe}: {len(summaries)} recordings, {saved} episodes saved of {attempted} "
          f"attempted in {wall:.1f} s -> {cfg.root}")  # fmt: skip
    return 0
