"""`roboassist eval --suite=<name>`: the paper's experiments and the experts' closed-loop suite.

roboassist eval --suite=all --quick                 # every paper suite, small n (a smoke run, minutes)
roboassist eval --suite=all --workers=2             # the full run: leave it overnight
roboassist eval --suite=request_order --request_order.episodes=2000
roboassist eval --suite=safety --safety.vlm_delays_s='[0.1,0.25]'
roboassist eval --suite=calibration --calibration.rows=outputs/bench/deploy.jsonl   # calibrated from physics
roboassist eval --suite=experts                     # every shipped expert, 50 held-out seeds
roboassist eval --suite=experts --experts='[grasp_bottle]' --episodes=10 --scripted=false
roboassist eval --suite=experts --baselines='{act: outputs/train/act}'   # stock ACT beside ours

Each suite writes ``<output_dir>/<suite>/{report.md, *.png, *.svg, episodes.jsonl}``; ``--suite=all``
also ``<output_dir>/report.md``. A rerun with the same settings continues from the rows it finds.
The top-level ``--episodes``, ``--experts`` ... flags are the experts suite's; each paper suite has
its own (``--<suite>.episodes``, ``--<suite>.quick_episodes``, ``--<suite>.seed0``, ...).
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from roboassist_vla.eval.errors import EvalConfigError
from roboassist_vla.eval.expert_suite import ExpertSuiteConfig, run_suite, write_report
from roboassist_vla.eval.suites import calibration, multi_object, request_order, safety, single_object
from roboassist_vla.eval.suites.base import SuiteReport, SuiteRun
from roboassist_vla.eval.suites.combined import write_combined
from roboassist_vla.paths import outputs_root
from roboassist_vla.scripts.checks import input_dir, output_dir, parse_config

#: The paper's suites in report order: name → run(config, SuiteRun).
PAPER_SUITES: dict[str, Callable[[Any, SuiteRun], SuiteReport]] = {
    single_object.NAME: single_object.run,
    multi_object.NAME: multi_object.run,
    request_order.NAME: request_order.run,
    safety.NAME: safety.run,
    calibration.NAME: calibration.run,
}
SUITES = ("experts", *PAPER_SUITES, "all")
#: Switches that may be given bare (``--quick``), as the README writes them; draccus wants a value.
SWITCHES = ("--quick", "--with_experts")
QUICK_EXPERT_EPISODES = 5


@dataclass
class EvalConfig(ExpertSuiteConfig):
    """``suite``: which suite runs (``all``: every paper suite, one combined report); ``workers``:
    processes running a suite's episodes; ``quick``: each suite's ``quick_episodes`` (the experts
    suite: at most 5); ``with_experts``: ``--suite=all`` runs the experts suite too. The other
    top-level flags are the experts suite's, ``--<suite>.*`` each paper suite's."""

    output_dir: Path = field(default_factory=lambda: outputs_root() / "eval")
    suite: str = "experts"
    workers: int = 2
    quick: bool = False
    single_object: single_object.SingleObjectConfig = field(default_factory=single_object.SingleObjectConfig)
    multi_object: multi_object.MultiObjectConfig = field(default_factory=multi_object.MultiObjectConfig)
    request_order: request_order.RequestOrderConfig = field(default_factory=request_order.RequestOrderConfig)
    safety: safety.SafetySuiteConfig = field(default_factory=safety.SafetySuiteConfig)
    calibration: calibration.CalibrationSuiteConfig = field(
        default_factory=calibration.CalibrationSuiteConfig
    )
    # Last on purpose: draccus 0.11 fails reading the docstring of a nested config that ends a class.
    with_experts: bool = False

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.suite not in SUITES:
            raise EvalConfigError("suite", self.suite, f"one of {list(SUITES)}")
        if not 1 <= self.workers <= 16:
            raise EvalConfigError("workers", self.workers, "an integer in [1, 16]")


def _experts(cfg: EvalConfig) -> SuiteReport:
    input_dir("checkpoints", cfg.checkpoints)
    for label, root in cfg.baselines.items():
        input_dir(f"baselines.{label}", root)
    episodes = min(cfg.episodes, QUICK_EXPERT_EPISODES) if cfg.quick else cfg.episodes
    expert_cfg = replace(cfg, output_dir=cfg.output_dir / "experts", episodes=episodes)
    rows = run_suite(expert_cfg)
    return SuiteReport("experts", write_report(expert_cfg, rows), ["success.png"], len(rows))


def run(cfg: EvalConfig, command: str) -> list[SuiteReport]:
    """Every suite ``cfg.suite`` names, in order; ``--suite=all`` also writes the combined report."""
    names = [*(["experts"] if cfg.with_experts else []), *PAPER_SUITES] if cfg.suite == "all" else [cfg.suite]
    reports, wall = [], {}
    for name in names:
        t0 = time.perf_counter()
        if name == "experts":
            report = _experts(cfg)
        else:
            ctx = SuiteRun(cfg.output_dir / name, cfg.workers, cfg.quick, cfg.progress, command)
            report = PAPER_SUITES[name](getattr(cfg, name), ctx)
        wall[name] = time.perf_counter() - t0
        print(f"{name}: {report.rows} episodes in {wall[name]:.0f} s -> {cfg.output_dir / name}/report.md")
        reports.append(report)
    if cfg.suite == "all":
        write_combined(cfg.output_dir, reports, wall, command, cfg.quick)
        print(f"all: {sum(wall.values()):.0f} s -> {cfg.output_dir}/report.md")
    return reports


def main(argv: Sequence[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    flags = [f"{a}=true" if a in SWITCHES else a for a in args]
    cfg = parse_config(EvalConfig, flags, "roboassist eval")
    output_dir("output_dir", cfg.output_dir)
    reports = run(cfg, " ".join(["roboassist eval", *args]))
    if len(reports) == 1:
        print(reports[0].markdown)
    return 0
