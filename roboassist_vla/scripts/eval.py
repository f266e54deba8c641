"""`roboassist eval --suite=experts`: closed-loop evaluation suites with statistics, a report and a plot.

roboassist eval --suite=experts                                # every shipped expert, 50 held-out seeds
roboassist eval --suite=experts --experts='[grasp_bottle]' --episodes=10 --scripted=false
roboassist eval --suite=experts --baselines='{act: outputs/train/act}'   # stock ACT beside ours
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

from roboassist_vla.eval.expert_suite import ExpertSuiteConfig, run_suite, write_report
from roboassist_vla.policies.errors import PolicyConfigError
from roboassist_vla.scripts.checks import input_dir, output_dir, parse_config

SUITES = ("experts",)


@dataclass
class EvalConfig:
    suite: str = "experts"
    experts: ExpertSuiteConfig = field(default_factory=ExpertSuiteConfig)

    def __post_init__(self) -> None:
        if self.suite not in SUITES:
            raise PolicyConfigError("suite", self.suite, f"one of {list(SUITES)}")


def main(argv: Sequence[str] | None = None) -> int:
    # The suite's own flags sit at the top level (--episodes=...), as the README's commands use them.
    args = list(argv or [])
    suite = [a for a in args if a.startswith("--suite=")]
    rest = [
        a if a.startswith(("--suite=", "--config_path")) else "--experts." + a[2:]
        for a in args
        if a.startswith("--") and not a.startswith("--suite=")
    ]
    cfg = parse_config(EvalConfig, [*suite, *rest], "roboassist eval")
    input_dir("checkpoints", cfg.experts.checkpoints)
    for label, root in cfg.experts.baselines.items():
        input_dir(f"baselines.{label}", root)
    output_dir("output_dir", cfg.experts.output_dir)
    rows = run_suite(cfg.experts)
    print(write_report(cfg.experts, rows))
    print(f"-> {cfg.experts.output_dir}/report.md, success.png, episodes.jsonl")
    return 0
