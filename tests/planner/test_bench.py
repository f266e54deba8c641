"""`roboassist plan-bench` and its wrapper bench/planner.py, end to end on a few episodes: the
report, the plot and the numbers are written, every ratio carries a paired bootstrap interval, and
a bad flag is one line naming it."""

from __future__ import annotations

import json
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

BENCH = Path(__file__).resolve().parents[2] / "bench" / "planner.py"


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, *args], capture_output=True, text=True, timeout=300, cwd=BENCH.parents[1]
    )


def test_plan_bench_writes_report_plot_and_paired_ratios(tmp_path: Path) -> None:
    out = tmp_path / "bench"
    result = _run(
        "-m", "roboassist_vla.cli", "plan-bench", "--scenario=request_order_later", "--episodes=5",
        "--workers=1", "--same_state_samples=3", "--planner_error.p_task=0.05", f"--output_dir={out}",
        "--progress=false",
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    report = (out / "report.md").read_text()
    assert "request_order_later — planner errors off" in report
    assert "request_order_later — planner errors p_task=0.05" in report  # on and off in one run
    assert "k* after the first pending task" in report and "Command: `roboassist plan-bench" in report
    ET.fromstring((out / "plot.svg").read_text())  # well-formed SVG
    cells = json.loads((out / "results.json").read_text())
    assert [c["setup"]["errors"]["p_task"] for c in cells] == [0.0, 0.05]
    for cell in cells:
        for ratios in cell["ratios"].values():
            for r in ratios.values():
                # 0/0 (no pair in which either method re-planned a task) is reported as nan.
                assert r["low"] <= r["value"] <= r["high"] or r["value"] != r["value"]
        res = cell["reports"]["RoboAssist (residual)"]
        assert (
            res["update"]["post_update_uncached_tokens"]["mean"] < res["update"]["post_update_tokens"]["mean"]
        )


def test_bench_wrapper_and_bad_flags(tmp_path: Path) -> None:
    result = _run(
        str(BENCH), "--scenario=single_object", "--episodes=3", "--workers=1", f"--output_dir={tmp_path}",
        "--progress=false",
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert "single_object — planner errors off" in (tmp_path / "report.md").read_text()
    for flag, field in (
        ("--scenario=nope", "scenario"),
        ("--latency.decode_tokens_per_s=0", "decode_tokens_per_s"),
        ("--backend.type=gpt", "backend.type"),
        ("--planner_error.p_task=1.5", "p_task"),
        ("--episodes=abc", "episodes"),
    ):
        bad = _run("-m", "roboassist_vla.cli", "plan-bench", flag, f"--output_dir={tmp_path}")
        assert bad.returncode != 0
        assert len(bad.stderr.strip().splitlines()) == 1 and field in bad.stderr, (flag, bad.stderr[-500:])
