"""`roboassist plan-bench` and its wrapper bench/planner.py, end to end on a few episodes: the
report, the plot and the numbers are written, every ratio carries a paired bootstrap interval, and
a bad flag is one line naming it."""

from __future__ import annotations

import json
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

from roboassist_vla.planner.backends.reference_server import ReferencePlanServer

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
    ET.fromstring((out / "plot.svg").read_text())  # well-formed SVG (matplotlib's)
    assert (out / "plot.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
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


def test_measured_latency_through_a_local_openai_compatible_server(tmp_path: Path) -> None:
    """`--backend.type=llm --latency.source=measured` against a real HTTP server on 127.0.0.1 that
    plans from the prompt alone and takes time per generated token: every method's calls go over
    HTTP, and the measured ratio shows residual replanning's shorter replies."""
    server = ReferencePlanServer(decode_s_per_token=0.0004, overhead_s=0.002).start()
    try:
        out = tmp_path / "llm"
        result = _run(
            str(BENCH), "--scenario=paper_request_order", "--episodes=2", "--workers=1", "--backend.type=llm",
            f"--backend.base_url={server.base_url}", "--latency.source=measured", "--utterances=false",
            f"--output_dir={out}", "--progress=false",
        )  # fmt: skip
        assert result.returncode == 0, result.stderr[-2000:]
        assert server.requests > 10
    finally:
        server.stop()
    report = (out / "report.md").read_text()
    assert "measured wall time of each planning call" in report
    (cell,) = json.loads((out / "results.json").read_text())
    ratio = cell["ratios"]["RoboAssist (residual) / FullReplan"]["latency_s"]
    assert 0 < ratio["value"] < 1, ratio
    res = cell["reports"]["RoboAssist (residual)"]["update"]["latency_s"]["mean"]
    assert res >= 0.002  # at least the server's own overhead: the time is the HTTP call's


def test_plan_bench_studies(tmp_path: Path) -> None:
    result = _run(
        str(BENCH), "--scenario=none", "--scaling_seeds=2", "--cycle_seeds=0", f"--output_dir={tmp_path}",
        "--progress=false",
    )  # fmt: skip
    assert result.returncode == 0, result.stderr[-2000:]
    report = (tmp_path / "report.md").read_text()
    assert "## Scaling: one two-delivery swap" in report and "| 80 (80) | tail |" in report
    assert "## Utterance reading" in report and "| heldout |" in report
    bad = _run(str(BENCH), "--sensitivity=0.1,x", f"--output_dir={tmp_path}")
    assert bad.returncode != 0 and "sensitivity" in bad.stderr
