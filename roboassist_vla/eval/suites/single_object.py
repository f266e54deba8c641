"""``single_object``: one delivery per trial, per object class (the paper's Fig. comparison (a)).

Scripted FSM, Reactive agent and RoboAssist on the same seeded symbolic episodes of the
``single_object`` scenario (one need drawn by the seed; the surgeon performs the stages up to it).
Success = the correct object delivered in the required mode, gates respected, within budget.
"""

from __future__ import annotations

from dataclasses import dataclass

from matplotlib.figure import Figure

from roboassist_vla.eval import paper_results as paper
from roboassist_vla.eval.figures import rate_bars, save_figure
from roboassist_vla.eval.paired_comparison import success_line
from roboassist_vla.eval.planner_benchmark import FSM, REACTIVE, RESIDUAL
from roboassist_vla.eval.suites.base import (
    PHYSICAL_NOT_RUN,
    SYMBOLIC,
    SuiteReport,
    SuiteRun,
    header,
    write_report,
)
from roboassist_vla.eval.suites.symbolic_rows import SymbolicSuiteConfig, run_symbolic
from roboassist_vla.eval.suites.tables import (
    by_method,
    cell,
    failure_lines,
    success_of,
    success_table,
)

NAME = "single_object"
METHODS = (FSM, REACTIVE, RESIDUAL)


@dataclass
class SingleObjectConfig(SymbolicSuiteConfig):
    """Seeds and procedure of the single-object suite (``--single_object.episodes=...``)."""


def run(cfg: SingleObjectConfig, ctx: SuiteRun) -> SuiteReport:
    seeds, rows = run_symbolic(NAME, NAME, cfg, ctx, METHODS)
    by = by_method(rows)
    classes = sorted({r["objects"][0] for r in rows})
    per_class = {
        m: {c: {s: r for s, r in by[m].items() if r["objects"][0] == c} for c in classes} for m in METHODS
    }
    lines = header(
        "Single-object assistance (paper Fig. comparison (a))", ctx, seeds, [SYMBOLIC, PHYSICAL_NOT_RUN]
    )
    lines += ["## Success over all object classes", ""]
    lines += success_table(METHODS, by, paper.SINGLE_OBJECT_SUCCESS)
    lines += ["", "## Success per object class (ours, symbolic)", ""]
    lines += ["| object class | " + " | ".join(METHODS) + " |", "|---|" + "---|" * len(METHODS)]
    for c in classes:
        lines.append(f"| {c} | " + " | ".join(cell(success_of(per_class[m][c])) for m in METHODS) + " |")
    ok = {m: {s: bool(r["success"]) for s, r in by[m].items()} for m in METHODS}
    lines += ["", "## Paired comparisons", ""]
    lines += [success_line(RESIDUAL, b, ok[RESIDUAL], ok[b]) for b in (FSM, REACTIVE)]
    lines += ["", "## Failures (most common reasons)", "", *failure_lines(METHODS, by)]

    fig = Figure(figsize=(max(6.0, 1.1 * len(classes) + 2.5), 3.4))
    groups = ["all", *classes]
    series = {m: [success_of(by[m]), *(success_of(per_class[m][c]) for c in classes)] for m in METHODS}
    refs = {m: [paper.SINGLE_OBJECT_SUCCESS[m]] for m in METHODS}
    rate_bars(fig.subplots(), groups, series, refs)
    fig.suptitle("single-object success — symbolic (uncalibrated); ◆ paper, n=15", fontsize=9)
    figures = save_figure(fig, ctx.folder, "success")
    lines += ["", "Figure: `success.png` / `success.svg`."]
    headline = [f"{m}: {success_of(by[m])}" for m in METHODS]
    return SuiteReport(NAME, write_report(ctx, lines), figures, len(rows), headline)
