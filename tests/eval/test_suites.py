"""Each paper suite, tiny: report, figures (PNG and SVG) and one JSONL row per episode; the CLI."""

from __future__ import annotations

import json

import pytest

from roboassist_vla.cli import main as cli_main
from roboassist_vla.scripts.eval import main as eval_main

SYMBOLIC = {
    "single_object": (3, ["success"], "93.3% (n=15)"),
    "multi_object": (3, ["multi_object"], "85.7% (n=7)"),
    "request_order": (4, ["request_order"], "1.2 ± 0.21 s (n=10)"),
}


def _rows(folder) -> list[dict]:
    return [json.loads(x) for x in (folder / "episodes.jsonl").read_text().splitlines()]


def _check_outputs(folder, figures: list[str]) -> str:
    for name in figures:
        assert (folder / f"{name}.png").stat().st_size > 5000
        assert (folder / f"{name}.svg").read_text().lstrip().startswith("<?xml")
    return (folder / "report.md").read_text()


@pytest.mark.parametrize("suite", list(SYMBOLIC))
def test_symbolic_suite_writes_report_figures_and_rows(suite, tmp_path):
    methods, figures, paper = SYMBOLIC[suite]
    # single_object also checks the bare --quick switch (its quick_episodes), the others --<suite>.episodes.
    n = ["--quick", f"--{suite}.quick_episodes=2"] if suite == "single_object" else [f"--{suite}.episodes=2"]
    assert (
        eval_main([f"--suite={suite}", f"--output_dir={tmp_path}", *n, "--workers=1", "--progress=false"])
        == 0
    )
    rows = _rows(tmp_path / suite)
    assert len(rows) == 2 * methods and {r["seed"] for r in rows} == {0, 1}
    assert all(
        {"method", "seed", "success", "end_time_s", "post_update_tokens", "wall_s"} <= set(r) for r in rows
    )
    report = _check_outputs(tmp_path / suite, figures)
    assert "symbolic (uncalibrated)" in report and "not yet run: physical" in report
    assert paper in report and "McNemar" in report


def test_request_order_resumes_from_its_rows(tmp_path):
    args = ["--suite=request_order", f"--output_dir={tmp_path}", "--workers=1", "--progress=false"]
    eval_main([*args, "--request_order.episodes=2"])
    before = {(r["method"], r["seed"]): r["wall_s"] for r in _rows(tmp_path / "request_order")}
    eval_main([*args, "--request_order.episodes=3"])
    after = _rows(tmp_path / "request_order")
    assert len(after) == 4 * 3  # the 8 rows kept, 4 new ones for seed 2
    assert {(r["method"], r["seed"]): r["wall_s"] for r in after if r["seed"] < 2} == before


def test_safety_suite_writes_profile_protection_and_response_times(tmp_path):
    assert (
        eval_main(
            [
                "--suite=safety",
                f"--output_dir={tmp_path}",
                "--safety.episodes=2",
                "--safety.profile_runs=1",
                "--safety.vlm_delays_s=[0.1]",
                "--workers=1",
                "--progress=false",
            ]
        )
        == 0
    )
    rows = _rows(tmp_path / "safety")
    by = {(r["method"], r["seed"]): r for r in rows}
    assert len(rows) == 1 + 2 * 4
    profile = by[("L1 navigation profile", 0)]
    assert profile["success"] and 0 < profile["d_min_m"] < 0.5  # slowed down and stopped outside Ω_op
    assert min(profile["profile"]["alpha"]) < 0.2 < max(profile["profile"]["alpha"]) == 1.0
    assert by[("force pathway", 0)]["latency_ticks"] == 1  # e^F on the tick after the spike
    assert all(by[("blind zone, L3 on", s)]["success"] for s in (0, 1))
    report = _check_outputs(tmp_path / "safety", ["safety"])
    assert "20.11 ms" in report and "4.833 s" in report and "not yet run: physical" in report


@pytest.mark.parametrize(
    ("argv", "code", "says"),
    [
        (["--suite=nope"], 1, "suite='nope': expected one of"),
        (["--workers"], 2, "argument --workers: expected one argument"),  # no value: a usage error
    ],
)
def test_bad_flags_are_one_line_errors(argv, code, says, capsys):
    assert cli_main(["eval", *argv]) == code
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"roboassist eval: error: {says}"), err
