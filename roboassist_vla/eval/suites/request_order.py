"""``request_order``: one request-order update per trial (the paper's table planning_ablation).

Scripted FSM, Reactive agent, FullReplan and RoboAssist on the same seeded symbolic episodes of
the ``paper_request_order`` scenario (the whole procedure; one update at 10-70 % of the nominal
time reorders 2-3 undelivered deliveries of the current or the next stage). Success = every
delivery in the updated order within budget, nothing unplanned. Replanning latency = from accepting
the update to committing the revised queue, in seconds of the explicit LLM latency model;
post-update tokens = planning input + output tokens from the update to the trial's end (o200k BPE of
what an LLM would have been sent and replied). Both over the trials where the method accepted the
update (the FSM never plans: N/A).
"""

from __future__ import annotations

from dataclasses import dataclass

from roboassist_vla.eval import paper_results as paper
from roboassist_vla.eval.figures import save_figure, success_figure
from roboassist_vla.eval.paired_comparison import lower_is_better_line, success_line
from roboassist_vla.eval.planner_benchmark import FSM, FULL, REACTIVE, RESIDUAL
from roboassist_vla.eval.statistics import summarize
from roboassist_vla.eval.suites.base import (
    PHYSICAL_NOT_RUN,
    SYMBOLIC,
    SuiteReport,
    SuiteRun,
    header,
    write_report,
)
from roboassist_vla.eval.suites.symbolic_rows import SymbolicSuiteConfig, run_symbolic
from roboassist_vla.eval.suites.tables import by_method, cell, failure_lines, success_of

NAME = "request_order"
SCENARIO = "paper_request_order"
METHODS = (FSM, REACTIVE, FULL, RESIDUAL)
PLANNERS = (REACTIVE, FULL, RESIDUAL)


@dataclass
class RequestOrderConfig(SymbolicSuiteConfig):
    """Seeds and procedure of the request-order suite (``--request_order.episodes=...``)."""


def _metric(rows, key: str, scale: float = 1.0) -> dict[int, float]:
    return {s: r[key] * scale for s, r in rows.items() if r["update_accepted"]}


def _mean_sd(values: dict[int, float], fmt: str) -> str:
    s = summarize(list(values.values()))
    return "N/A" if s.n == 0 else f"{s.mean:{fmt}} ± {s.sd:{fmt}} (n={s.n})"


def interval_statement(by) -> str:
    """Whether RoboAssist's success interval excludes FullReplan's and the Reactive agent's, plainly;
    where it does not, on how many paired seeds the two differ at all (why the intervals overlap)."""
    ours = success_of(by[RESIDUAL])
    parts = []
    for b in (FULL, REACTIVE):
        other = success_of(by[b])
        span = f"RoboAssist's interval [{100 * ours.low:.1f}, {100 * ours.high:.1f}]"
        theirs = f"{b}'s [{100 * other.low:.1f}, {100 * other.high:.1f}]"
        if ours.low > other.high:
            parts.append(f"{span} lies above {theirs}: excluded")
            continue
        seeds = sorted(set(by[RESIDUAL]) & set(by[b]))
        differ = sum(bool(by[RESIDUAL][s]["success"]) != bool(by[b][s]["success"]) for s in seeds)
        parts.append(
            f"{span} does **not** exclude {theirs}: the two differ on {differ} of {len(seeds)} paired seeds "
            "(their failure reasons are listed below)"
        )
    return "; ".join(parts) + "."


def run(cfg: RequestOrderConfig, ctx: SuiteRun) -> SuiteReport:
    seeds, rows = run_symbolic(NAME, SCENARIO, cfg, ctx, METHODS)
    by = by_method(rows)
    latency = {m: _metric(by[m], "latency_s") for m in PLANNERS}
    ktokens = {m: _metric(by[m], "post_update_tokens", 1e-3) for m in PLANNERS}
    lines = header(
        "Request-order adaptation and planning overhead (paper table planning_ablation)",
        ctx,
        seeds,
        [SYMBOLIC, PHYSICAL_NOT_RUN],
    )
    lines += [
        "| method | success, ours [95% Wilson] | paper | replanning latency s, ours (mean ± SD) | paper "
        "| post-update tokens k, ours (mean ± SD) | paper |",
        "|---|---|---|---|---|---|---|",
    ]
    for m in METHODS:
        lat = _mean_sd(latency[m], ".2f") if m in latency else "N/A"
        tok = _mean_sd(ktokens[m], ".2f") if m in ktokens else "N/A"
        lines.append(
            f"| {m} | {cell(success_of(by[m]))} | {paper.REQUEST_ORDER_SUCCESS[m]} | {lat} "
            f"| {paper.REPLANNING_LATENCY_S.get(m, 'N/A')} | {tok} "
            f"| {paper.POST_UPDATE_KTOKENS.get(m, 'N/A')} |"
        )
    lines += [
        "",
        "Latency: seconds of the explicit LLM latency model (per-attempt overhead + prefill + decode of "
        "the call's tokens), not a served LLM; tokens: o200k BPE counts of the deterministic backend's "
        "prompts and replies. n for latency and tokens = trials where the method accepted the update.",
        "",
        "## Do the success intervals separate?",
        "",
        interval_statement(by),
        "",
        "## Paired comparisons",
        "",
    ]
    ok = {m: {s: bool(r["success"]) for s, r in by[m].items()} for m in METHODS}
    lines += [success_line(RESIDUAL, b, ok[RESIDUAL], ok[b]) for b in (FSM, REACTIVE, FULL)]
    for b in (FULL, REACTIVE):
        lines.append(
            lower_is_better_line("replanning latency", "s", RESIDUAL, b, latency[RESIDUAL], latency[b])
        )
        lines.append(
            lower_is_better_line("post-update tokens", "k", RESIDUAL, b, ktokens[RESIDUAL], ktokens[b])
        )
    lines += ["", "## Failures (most common reasons)", "", *failure_lines(METHODS, by)]

    rates = {m: success_of(by[m]) for m in METHODS}
    fig, ax_lat, ax_tok = success_figure(
        "request order", rates, paper.REQUEST_ORDER_SUCCESS, "success (n per method in the report)"
    )
    for ax, values, refs, label in (
        (ax_lat, latency, paper.REPLANNING_LATENCY_S, "replanning latency, s (latency model)"),
        (ax_tok, ktokens, paper.POST_UPDATE_KTOKENS, "post-update tokens, k"),
    ):
        data = [list(values[m].values()) or [float("nan")] for m in PLANNERS]
        ax.boxplot(data, showfliers=False)
        for i, m in enumerate(PLANNERS, start=1):
            ax.errorbar(
                i + 0.3,
                refs[m].value,
                yerr=refs[m].sd,
                fmt="kD",
                ms=4,
                capsize=3,
                label="paper mean ± SD (n=10)" if i == 1 else None,
            )
        ax.set_xticks(range(1, len(PLANNERS) + 1), [m.split(" (")[0] for m in PLANNERS], fontsize=8)
        ax.set_ylabel(label, fontsize=8)
        ax.set_ylim(bottom=0)
        ax.legend(fontsize=7)
    fig.suptitle("request-order adaptation — symbolic (uncalibrated)", fontsize=9)
    figures = save_figure(fig, ctx.folder, "request_order")
    lines += ["", "Figure: `request_order.png` / `request_order.svg`."]
    headline = [f"{m}: {success_of(by[m])}" for m in METHODS] + [interval_statement(by)]
    return SuiteReport(NAME, write_report(ctx, lines), figures, len(rows), headline)
