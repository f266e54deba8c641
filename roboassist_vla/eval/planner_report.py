"""Markdown report and SVG plot of planner-benchmark cells (pure Python: no plotting library).

matplotlib is not installed in this environment, so the plot is written as a small standalone SVG
(bars with 95 % interval whiskers), which any browser or markdown viewer renders.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from html import escape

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


def svg_plot(cells: Sequence[ScenarioResult]) -> str:
    """Per cell: success rates with Wilson intervals, and RoboAssist / FullReplan ratios with bootstrap
    intervals (latency, post-update tokens, re-planned tasks; 1 = no saving)."""
    colors = {RESIDUAL: "#1f77b4", FULL: "#ff7f0e", "Reactive agent": "#2ca02c", FSM: "#7f7f7f"}
    ratio_keys = ("latency_s", "post_update_tokens", "post_update_replanned_tasks")
    panel_w, panel_h, top, left = 300, 190, 40, 50
    width = left + 2 * panel_w + 40
    height = top + len(cells) * (panel_h + 50) + 40
    out = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
        'font-family="sans-serif" font-size="11">',
        f'<rect width="{width}" height="{height}" fill="white"/>',
        f'<text x="{left}" y="20" font-size="13">success [95% Wilson] (left); RoboAssist / FullReplan, '
        "paired 95% bootstrap (right)</text>",
    ]

    def bars(x0: float, y0: float, values: list[tuple[str, float, float, float, str]], vmax: float) -> None:
        out.append(
            f'<line x1="{x0}" y1="{y0 + panel_h}" x2="{x0 + panel_w - 20}" y2="{y0 + panel_h}" '
            'stroke="black"/>'
        )
        out.append(f'<line x1="{x0}" y1="{y0}" x2="{x0}" y2="{y0 + panel_h}" stroke="black"/>')
        for tick in (0.0, 0.5, 1.0):
            y = y0 + panel_h * (1 - tick / vmax)
            out.append(f'<text x="{x0 - 6}" y="{y + 4}" text-anchor="end">{tick:g}</text>')
            out.append(f'<line x1="{x0}" y1="{y}" x2="{x0 + panel_w - 20}" y2="{y}" stroke="#ddd"/>')
        bw = (panel_w - 40) / max(len(values), 1)
        for i, (label, v, lo, hi, color) in enumerate(values):
            x = x0 + 10 + i * bw
            if math.isnan(v):
                out.append(
                    f'<text x="{x + bw / 2 - 4}" y="{y0 + panel_h - 4}" text-anchor="middle">N/A</text>'
                )
            else:
                y = y0 + panel_h * (1 - v / vmax)
                out.append(
                    f'<rect x="{x}" y="{y}" width="{bw - 8}" height="{y0 + panel_h - y}" fill="{color}"/>'
                )
                cx, ylo, yhi = (
                    x + (bw - 8) / 2,
                    y0 + panel_h * (1 - lo / vmax),
                    y0 + panel_h * (1 - hi / vmax),
                )
                out.append(f'<line x1="{cx}" y1="{ylo}" x2="{cx}" y2="{yhi}" stroke="black"/>')
                out.append(f'<text x="{cx}" y="{y - 3}" text-anchor="middle">{v:.2f}</text>')
            out.append(
                f'<text x="{x + (bw - 8) / 2}" y="{y0 + panel_h + 14}" '
                f'text-anchor="middle">{escape(label)}</text>'
            )

    for row, cell in enumerate(cells):
        y0 = top + 20 + row * (panel_h + 50)
        out.append(f'<text x="{left}" y="{y0 - 6}" font-size="12">{escape(cell_title(cell))}</text>')
        success = [
            (m.split(" ")[0], rep.success_rate, rep.ci_low, rep.ci_high, colors.get(m, "#999"))
            for m, rep in cell.reports.items()
        ]
        bars(left, y0, success, 1.0)
        vs = cell.ratios[f"{RESIDUAL} / {FULL}"]
        ratios = [
            (k.replace("post_update_", "").replace("_", " ").replace("replanned tasks", "tasks"),
             vs[k].value, vs[k].low, vs[k].high, colors[RESIDUAL])
            for k in ratio_keys
        ]  # fmt: skip
        bars(left + panel_w + 20, y0, ratios, 1.2)
    out.append("</svg>")
    return "\n".join(out)
