"""`roboassist eval --suite=experts`: closed-loop evaluation suites with statistics, a report and a plot.

roboassist eval --suite=experts                                # every shipped expert, 50 held-out seeds
roboassist eval --suite=experts --experts='[grasp_bottle]' --episodes=10 --scripted=false
roboassist eval --suite=experts --baselines='{act: outputs/train/act}'   # stock ACT beside ours
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from roboassist_vla.eval.expert_suite import ExpertSuiteConfig, run_suite, write_report
from roboassist_vla.policies.errors import PolicyConfigError
from roboassist_vla.scripts.checks import input_dir, output_dir, parse_config

SUITES = ("experts",)


@dataclass
class EvalConfig(ExpertSuiteConfig):
    """``suite``: which suite runs; the rest are the suite's settings (``--episodes=...``)."""

    suite: str = "experts"

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.suite not in SUITES:
            raise PolicyConfigError("suite", self.suite, f"one of {list(SUITES)}")


def main(argv: Sequence[str] | None = None) -> int:
    cfg = parse_config(EvalConfig, argv, "roboassist eval")
    input_dir("checkpoints", cfg.checkpoints)
    for label, root in cfg.baselines.items():
        input_dir(f"baselines.{label}", root)
    output_dir("output_dir", cfg.output_dir)
    rows = run_suite(cfg)
    print(write_report(cfg, rows))
    print(f"-> {cfg.output_dir}/report.md, success.png, episodes.jsonl")
    return 0
