"""``multi_object``: four ordered deliveries per trial (the paper's Fig. comparison (a, b) and the
efficiency figure).

Scripted FSM, Reactive agent and RoboAssist on the same seeded symbolic episodes of the
``multi_object`` scenario (four consecutive needs from a seeded start). Reported: success; the
cumulative completion at the four ordered subtask checkpoints (checkpoint j is complete when the
first j deliveries were made in the required order; checkpoint 4 is the trial's success, as in the
paper); completion times (simulated seconds) of the successful runs.
"""

from __future__ import annotations

from dataclasses import dataclass

from roboassist_vla.eval import paper_results as paper
from roboassist_vla.eval.figures import save_figure, success_figure
from roboassist_vla.eval.paired_comparison import lower_is_better_line, success_line
from roboassist_vla.eval.planner_benchmark import FSM, REACTIVE, RESIDUAL
from roboassist_vla.eval.statistics import Proportion, summarize, wilson_interval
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
    Rows,
    by_method,
    cell,
    failure_lines,
    success_of,
    success_table,
)

NAME = "multi_object"
METHODS = (FSM, REACTIVE, RESIDUAL)
CHECKPOINTS = 4


@dataclass
class MultiObjectConfig(SymbolicSuiteConfig):
    """Seeds and procedure of the multi-object suite (``--multi_object.episodes=...``)."""


def checkpoint_completion(rows: Rows) -> list[Proportion]:
    """Cumulative completion at checkpoints 1..4: the share of all trials whose first j deliveries
    were made in order (the last one: the trial succeeded)."""
    done = [
        sum(bool(r["success"]) if j == CHECKPOINTS else r["delivered"] >= j for r in rows.values())
        for j in range(1, CHECKPOINTS + 1)
    ]
    return [wilson_interval(k, len(rows)) for k in done]


def run(cfg: MultiObjectConfig, ctx: SuiteRun) -> SuiteReport:
    seeds, rows = run_symbolic(NAME, NAME, cfg, ctx, METHODS)
    by = by_method(rows)
    lines = header(
        "Multi-object assistance (paper Fig. comparison (a, b), completion times)",
        ctx,
        seeds,
        [SYMBOLIC, PHYSICAL_NOT_RUN],
    )
    lines += ["## Success (all four deliveries in the required order)", ""]
    lines += success_table(METHODS, by, paper.MULTI_OBJECT_SUCCESS)
    completion = {m: checkpoint_completion(by[m]) for m in METHODS}
    lines += ["", "## Cumulative completion at the four ordered subtask checkpoints", ""]
    lines += [
        "| method | " + " | ".join(f"subtask {j}" for j in range(1, 5)) + " | paper (n=7) |",
        "|---|" + "---|" * 5,
    ]
    for m in METHODS:
        ref = paper.MULTI_OBJECT_CHECKPOINTS.get(m)
        refs = " / ".join(f"{v:g}%" for v in ref) if ref else "not stated"
        lines.append(f"| {m} | " + " | ".join(cell(p) for p in completion[m]) + f" | {refs} |")
    times = {m: {s: r["end_time_s"] for s, r in by[m].items() if r["success"]} for m in METHODS}
    lines += ["", "## Completion time of the successful runs (simulated s, skill durations assumed)", ""]
    lines += ["| method | successful runs | mean ± SD s | p95 s |", "|---|---|---|---|"]
    for m in METHODS:
        t = summarize(list(times[m].values()))
        lines.append(f"| {m} | {t.n} | {t.mean:.1f} ± {t.sd:.1f} | {t.p95:.1f} |")
    lines.append(
        f"\nThe paper plots {paper.COMPLETION_TIME_RUNS} successful runs per method (values in the figure "
        "only), so no number of the paper stands beside these."
    )
    ok = {m: {s: bool(r["success"]) for s, r in by[m].items()} for m in METHODS}
    lines += ["", "## Paired comparisons", ""]
    lines += [success_line(RESIDUAL, b, ok[RESIDUAL], ok[b]) for b in (FSM, REACTIVE)]
    lines += [
        lower_is_better_line("completion time (both succeeded)", "s", RESIDUAL, b, times[RESIDUAL], times[b])
        for b in (FSM, REACTIVE)
    ]
    lines += ["", "## Failures (most common reasons)", "", *failure_lines(METHODS, by)]

    rates = {m: success_of(by[m]) for m in METHODS}
    fig, ax_cum, ax_time = success_figure("multi-object", rates, paper.MULTI_OBJECT_SUCCESS, "(a) success")
    for m in METHODS:
        ps = completion[m]
        ax_cum.errorbar(
            range(1, 5),
            [100 * p.rate for p in ps],
            yerr=[[100 * (p.rate - p.low) for p in ps], [100 * (p.high - p.rate) for p in ps]],
            marker="o",
            capsize=3,
            label=m,
        )
    for m, ref in paper.MULTI_OBJECT_CHECKPOINTS.items():
        ax_cum.plot(range(1, 5), ref, "kD--", ms=4, lw=0.8, label=f"paper, {m} (n=7)")
    ax_cum.set_xticks(range(1, 5), [f"subtask {j}" for j in range(1, 5)])
    ax_cum.set_ylim(0, 105)
    ax_cum.set_ylabel("cumulative completion, %")
    ax_cum.set_title("(b) cumulative completion", fontsize=9)
    ax_cum.legend(fontsize=7, loc="lower left")
    data = [list(times[m].values()) or [float("nan")] for m in METHODS]
    ax_time.boxplot(data, showfliers=False)
    for i, d in enumerate(data, start=1):
        ax_time.plot([i] * len(d), d, ".", alpha=0.3, ms=3)
    ax_time.set_xticks(range(1, len(METHODS) + 1), [m.split(" (")[0] for m in METHODS], fontsize=8)
    ax_time.set_ylabel("completion time, simulated s")
    ax_time.set_title("completion time of successful runs", fontsize=9)
    fig.suptitle("multi-object — symbolic (uncalibrated)", fontsize=9)
    figures = save_figure(fig, ctx.folder, "multi_object")
    lines += ["", "Figure: `multi_object.png` / `multi_object.svg`."]
    headline = [f"{m}: {success_of(by[m])}" for m in METHODS]
    return SuiteReport(NAME, write_report(ctx, lines), figures, len(rows), headline)
