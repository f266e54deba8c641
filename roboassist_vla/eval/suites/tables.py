"""Markdown tables the suites share: rows by method and seed, rates with Wilson intervals beside the
paper's, failure reasons."""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping, Sequence
from typing import Any

from roboassist_vla.eval.paper_results import PaperValue
from roboassist_vla.eval.statistics import Proportion, wilson_interval

Rows = Mapping[int, Mapping[str, Any]]


def by_method(rows: Sequence[Mapping[str, Any]]) -> dict[str, dict[int, Mapping[str, Any]]]:
    """method → seed → row."""
    out: dict[str, dict[int, Mapping[str, Any]]] = {}
    for r in rows:
        out.setdefault(r["method"], {})[r["seed"]] = r
    return out


def success_of(rows: Rows) -> Proportion:
    return wilson_interval(sum(bool(r["success"]) for r in rows.values()), len(rows))


def cell(p: Proportion) -> str:
    return f"{p.successes}/{p.trials} = {100 * p.rate:.1f}% [{100 * p.low:.1f}, {100 * p.high:.1f}]"


def success_table(
    methods: Sequence[str], rows: Mapping[str, Rows], paper: Mapping[str, PaperValue]
) -> list[str]:
    """| method | ours (symbolic) | paper (hardware) | per method."""
    lines = ["| method | success, ours (symbolic) [95% Wilson] | paper (hardware) |", "|---|---|---|"]
    for m in methods:
        ref = paper.get(m)
        lines.append(f"| {m} | {cell(success_of(rows[m]))} | {ref if ref is not None else 'N/A'} |")
    return lines


def failure_lines(methods: Sequence[str], rows: Mapping[str, Rows], top: int = 3) -> list[str]:
    """Per method: its most common failure reasons (the text up to the first detail) with counts."""
    lines = []
    for m in methods:
        reasons = Counter(
            r["failure"].split(":")[0].split("(")[0].split(";")[0].strip()
            for r in rows[m].values()
            if not r["success"]
        )
        listed = ", ".join(f"{k} ×{v}" for k, v in reasons.most_common(top)) or "none"
        lines.append(f"- {m}: {listed}")
    return lines
