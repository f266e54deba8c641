"""Markdown report and matplotlib plot of planner-benchmark cells."""

from __future__ import annotations

import math
from collections.abc import Sequence

from matplotlib.figure import Figure

from roboassist_vla.eval.planner_benchmark import FSM, FULL, RESIDUAL, ScenarioResult
from roboassist_vla.eval.statistics import Ratio, Summary

#: Ratio rows of the report: metric key → label.
RATIO_ROWS = {
    "latency_s": "replanning latency (latency model)",
    "latency_compute_ms": "replanning compute (measured)",
    "post_update_tokens": "post-update tokens",
    "post_update_uncached_tokens": "post-update tokens, uncached",
    "post_update_input_tokens": "post-update input tokens",
    "post_update_output_tokens": "post-update output tokens",
    "post_update_replanned_tasks": "post-update re-planned tasks",
    "post_update_attempts": "post-update planning attempts",
    "planning_tokens": "planning tokens, whole trial",
}


def _ms(s: Summary, fmt: str = ".2f") -> str:
    return "N/A" if s.n == 0 or math.isnan(s.mean) else f"{s.mean:{fmt}} / {s.p95:{fmt}}"


def _ratio(r: Ratio) -> str:
    return "N/A" if math.isnan(r.value) else f"{r.value:.2f}× [{r.low:.2f}, {r.high:.2f}] (n={r.n})"


def cell_title(cell: ScenarioResult) -> str:
    err = cell.setup.errors
    errors = f"planner errors p_task={err.p_task}" if err.enabled else "planner errors off"
    return f"{cell.scenario} — {errors}"


def scenario_markdown(cell: ScenarioResult) -> list[str]:
    setup = cell.setup
    lines = [
        f"## {cell_title(cell)}",
        "",
        f"{cell.description}. {cell.episodes} seeded episodes × {len(cell.reports)} methods, "
        f"{cell.wall_s:.1f} s; backend `{setup.backend.type}`; latency {setup.episode.latency.describe()}.",
        "",
        "| method | success [95% Wilson] | updated | latency s mean/p95 | compute ms mean/p95 "
        "| post-update tokens mean/p95 | uncached | re-planned tasks | attempts "
        "| trial planning tokens | aborted |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name, rep in cell.reports.items():
        u = rep.update
        if name == FSM:
            cells = ["N/A"] * 8
        else:
            cells = [
                _ms(u["latency_s"]),
                _ms(u["latency_compute_ms"], ".3f"),
                _ms(u["post_update_tokens"], ".0f"),
                _ms(u["post_update_uncached_tokens"], ".0f").split(" / ")[0],
                _ms(u["post_update_replanned_tasks"], ".1f").split(" / ")[0],
                _ms(u["post_update_attempts"], ".2f").split(" / ")[0],
                f"{rep.planning_tokens.mean:.0f}",
                str(rep.aborted),
            ]
        lines.append(f"| {name} | {rep.success} | {rep.n_updated} | " + " | ".join(cells) + " |")
    lines += ["", "Ratios, paired by seed (ratio of means, 95% percentile bootstrap):", ""]
    names = list(cell.ratios)
    lines += ["| metric | " + " | ".join(names) + " |", "|---|" + "---|" * len(names)]
    for key, label in RATIO_ROWS.items():
        lines.append(f"| {label} | " + " | ".join(_ratio(cell.ratios[n][key]) for n in names) + " |")
    if cell.same_state is not None:
        same = cell.same_state
        r, f = same.compute_ms["residual"], same.compute_ms["full"]
        lines += [
            "",
            f"Update cycle re-run on identical inputs by RoboAssist and FullReplan ({r.n} cycles): compute "
            f"{r.mean:.3f} vs {f.mean:.3f} ms (median of 15 runs each, GC paused). RoboAssist / FullReplan, "
            "ratio of sums, 95% bootstrap:",
            "",
        ]
        metrics = list(next(iter(same.groups.values())))
        lines += ["| k* | " + " | ".join(metrics) + " |", "|---|" + "---|" * len(metrics)]
        for group, ratios in same.groups.items():
            n = next(iter(ratios.values())).n
            lines.append(
                f"| {group} (n={n}) | "
                + " | ".join(_ratio(ratios[m]).split(" (n=")[0] for m in metrics)
                + " |"
            )
        res_c, full_c = same.components["residual"], same.components["full"]
        lines += [
            "",
            "Prompt tokens per context component over these cycles, RoboAssist / FullReplan: "
            + ", ".join(f"{k} {res_c.get(k, 0)}/{full_c.get(k, 0)}" for k in full_c)
            + ".",
        ]
        if same.placement:
            lines += [
                "",
                "Where k* lands per update cycle (tasks, mean / p95): "
                + "; ".join(f"{k} {_ms(v, '.2f')}" for k, v in same.placement.items())
                + ".",
            ]
    lines += [
        "",
        "Failures: " + "; ".join(f"{n}: {rep.failures or '{}'}" for n, rep in cell.reports.items()),
        "",
    ]
    return lines


def markdown(cells: Sequence[ScenarioResult], command: str, preamble: Sequence[str] = ()) -> str:
    lines = ["# Planner benchmark", "", f"Command: `{command}`", "", *preamble, ""]
    lines += ["| cell | success RoboAssist / FullReplan / Reactive / FSM | latency ratio vs FullReplan "
              "| post-update token ratio vs FullReplan | whole-trial planning-token ratio vs FullReplan |",
              "|---|---|---|---|---|"]  # fmt: skip
    for cell in cells:
        rates = " / ".join(f"{100 * cell.reports[m].success_rate:.1f}%" for m in cell.reports)
        vs = cell.ratios[f"{RESIDUAL} / {FULL}"]
        lines.append(
            f"| {cell_title(cell)} | {rates} | {_ratio(vs['latency_s'])} "
            f"| {_ratio(vs['post_update_tokens'])} "
            f"| {_ratio(vs['planning_tokens'])} |"
        )
    lines.append("")
    for cell in cells:
        lines += scenario_markdown(cell)
    return "\n".join(lines)


def plot(cells: Sequence[ScenarioResult]) -> Figure:
    """Per cell (one row): success rates with 95% Wilson intervals (left), and RoboAssist / FullReplan
    ratios with paired 95% bootstrap intervals (right: latency, post-update tokens, re-planned tasks;
    1 = no saving). Save it with :func:`roboassist_vla.eval.figures.save_figure`."""
    ratio_keys = ("latency_s", "post_update_tokens", "post_update_replanned_tasks")
    fig = Figure(figsize=(10, 2.8 * max(len(cells), 1)))
    axes = fig.subplots(max(len(cells), 1), 2, squeeze=False)
    for (ax_rate, ax_ratio), cell in zip(axes, cells, strict=False):
        reps = list(cell.reports.values())
        ax_rate.bar(
            range(len(reps)),
            [r.success_rate for r in reps],
            yerr=[[r.success_rate - r.ci_low for r in reps], [r.ci_high - r.success_rate for r in reps]],
            capsize=3,
            color=[f"C{i}" for i in range(len(reps))],
        )
        ax_rate.set_xticks(range(len(reps)), [r.method.split(" (")[0] for r in reps], fontsize=8)
        ax_rate.set_ylim(0, 1.05)
        ax_rate.set_ylabel("success [95% Wilson]", fontsize=8)
        ax_rate.set_title(cell_title(cell), fontsize=9)
        vs = cell.ratios[f"{RESIDUAL} / {FULL}"]
        values = [vs[k] for k in ratio_keys]
        ax_ratio.bar(
            range(len(values)),
            [0.0 if math.isnan(v.value) else v.value for v in values],
            yerr=[
                [0.0 if math.isnan(v.value) else v.value - v.low for v in values],
                [0.0 if math.isnan(v.value) else v.high - v.value for v in values],
            ],
            capsize=3,
            color="C0",
        )
        for i, v in enumerate(values):
            ax_ratio.text(
                i, 0.02, "N/A" if math.isnan(v.value) else f"{v.value:.2f}", ha="center", fontsize=8
            )
        ax_ratio.axhline(1.0, color="grey", lw=0.8, ls="--")
        labels = [
            k.replace("post_update_", "").replace("_", " ").replace("replanned tasks", "tasks")
            for k in ratio_keys
        ]
        ax_ratio.set_xticks(range(len(values)), labels, fontsize=8)
        ax_ratio.set_ylabel("RoboAssist / FullReplan", fontsize=8)
        ax_ratio.set_title("paired 95% bootstrap", fontsize=9)
    return fig
