"""The one report of ``roboassist eval --suite=all``: a summary table, then every suite's report."""

from __future__ import annotations

import re
from collections.abc import Sequence
from pathlib import Path

from roboassist_vla.eval.suites.base import SuiteReport


def _demoted(markdown: str, suite: str) -> str:
    """A suite's report one heading level down, its figure names relative to the combined report."""
    text = re.sub(r"^(#+) ", r"#\1 ", markdown, flags=re.MULTILINE)
    return re.sub(r"`([\w.-]+\.(?:png|svg))`", rf"`{suite}/\1`", text)


def write_combined(
    folder: Path, reports: Sequence[SuiteReport], wall_s: dict[str, float], command: str, quick: bool
) -> str:
    """``folder/report.md``: per suite its rows, wall time and headline results, then its report."""
    lines = ["# RoboAssist paper experiments, regenerated", "", f"Command: `{command}`", ""]
    if quick:
        lines += ["Quick run (small n): a smoke test of every suite, not a measurement to cite.", ""]
    lines += [
        f"Total wall time {sum(wall_s.values()):.0f} s. Each suite's folder holds its report, figures "
        "(PNG and SVG) and `episodes.jsonl` (one row per episode, every number recomputable).",
        "",
        "| suite | episodes | wall s | headline |",
        "|---|---|---|---|",
    ]
    for r in reports:
        lines.append(
            f"| [{r.suite}]({r.suite}/report.md) | {r.rows} | {wall_s[r.suite]:.0f} | "
            + "<br>".join(r.headline)
            + " |"
        )
    lines.append("")
    for r in reports:
        lines += [_demoted(r.markdown, r.suite), ""]
    text = "\n".join(lines).rstrip() + "\n"
    (folder / "report.md").write_text(text, encoding="utf-8")
    return text
