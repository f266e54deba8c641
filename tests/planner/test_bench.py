"""Smoke test of bench/planner.py: it runs end to end and reports both token counts and the split
of the update cycle by where k* falls."""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

BENCH = Path(__file__).resolve().parents[2] / "bench" / "planner.py"


def test_bench_runs_and_reports_paper_and_uncached_tokens(tmp_path: Path, capsys, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    spec = importlib.util.spec_from_file_location("bench_planner", BENCH)
    assert spec is not None and spec.loader is not None
    bench = importlib.util.module_from_spec(spec)
    monkeypatch.setitem(sys.modules, "bench_planner", bench)  # dataclasses and the worker pool need it
    spec.loader.exec_module(bench)
    out = tmp_path / "bench.json"
    args = ["--episodes", "6", "--workers", "1", "--latency-samples", "6", "--json", str(out)]
    assert bench.main(args) == 0
    text = capsys.readouterr().out
    assert "post_update_uncached_tokens" in text and "k* at the first pending task" in text
    data = json.loads(out.read_text())
    for rep in data["reports"]:
        if rep["method"] != "Scripted FSM":
            assert rep["post_update_uncached_tokens"]["mean"] < rep["post_update_tokens"]["mean"]
    assert {"post_update_tokens", "post_update_uncached_tokens", "latency_llm_model"} <= set(
        data["paired_ratios"]
    )
