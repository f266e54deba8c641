"""The one report of --suite=all: a summary row per suite, then each report one level down."""

from __future__ import annotations

from roboassist_vla.eval.suites.base import SuiteReport
from roboassist_vla.eval.suites.combined import write_combined


def test_combined_report_links_summarises_and_demotes(tmp_path):
    reports = [
        SuiteReport(
            "single_object",
            "# Single\n\n## Table\n\nFigure: `success.png` / `success.svg`.\n",
            [],
            6,
            ["a: 1"],
        ),
        SuiteReport("safety", "# Safety\n\ntext\n", [], 3, ["b: 2", "c: 3"]),
    ]
    text = write_combined(
        tmp_path, reports, {"single_object": 1.2, "safety": 30.0}, "roboassist eval --suite=all", True
    )
    assert (tmp_path / "report.md").read_text() == text
    assert "| [single_object](single_object/report.md) | 6 | 1 | a: 1 |" in text
    assert "| [safety](safety/report.md) | 3 | 30 | b: 2<br>c: 3 |" in text
    assert "\n## Single\n" in text and "\n### Table\n" in text and "\n## Safety\n" in text
    assert "`single_object/success.png` / `single_object/success.svg`" in text
    assert "Quick run" in text and "Total wall time 31 s" in text
