"""matplotlib figures of the suites: each saved as PNG and SVG, drawn on a bare ``Figure``.

A bare :class:`matplotlib.figure.Figure` renders through the Agg/SVG canvases directly: no pyplot
state, no display backend, safe in worker processes and tests.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

from matplotlib.axes import Axes
from matplotlib.figure import Figure

from roboassist_vla.eval.paper_results import PaperValue
from roboassist_vla.eval.statistics import Proportion

FORMATS = ("png", "svg")


def save_figure(fig: Figure, folder: Path, name: str) -> list[str]:
    """Write ``fig`` as ``folder/name.png`` and ``folder/name.svg``; returns the file names."""
    fig.tight_layout()
    names = []
    for ext in FORMATS:
        fig.savefig(folder / f"{name}.{ext}", dpi=120)
        names.append(f"{name}.{ext}")
    return names


def rate_bars(
    ax: Axes,
    groups: Sequence[str],
    series: Mapping[str, Sequence[Proportion | None]],
    paper: Mapping[str, Sequence[PaperValue | None]] | None = None,
) -> None:
    """Grouped bars of rates (%) with 95% Wilson whiskers, one series per method; the paper's value
    of a (series, group) as a black diamond on its bar where one exists."""
    width = 0.8 / max(len(series), 1)
    for i, (label, props) in enumerate(series.items()):
        offset = (i - (len(series) - 1) / 2) * width
        xs, ys, lo, hi = [], [], [], []
        for j, p in enumerate(props):
            if p is None or p.trials == 0:
                continue
            xs.append(j + offset)
            ys.append(100 * p.rate)
            lo.append(100 * (p.rate - p.low))
            hi.append(100 * (p.high - p.rate))
        ax.bar(xs, ys, width, yerr=[lo, hi], capsize=3, label=label)
        for j, value in enumerate((paper or {}).get(label, ())):
            if value is not None:
                ax.plot(j + offset, value.value, "kD", ms=5, label="_paper")
    if paper:
        ax.plot([], [], "kD", ms=5, label="paper (hardware)")
    ax.set_xticks(range(len(groups)), groups, rotation=15 if len(groups) > 3 else 0)
    ax.set_ylabel("success, % (95% Wilson)")
    ax.set_ylim(0, 105)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2, frameon=False)


def success_figure(
    group: str,
    rates: Mapping[str, Proportion],
    paper_rates: Mapping[str, PaperValue | None],
    title: str,
) -> tuple[Figure, Axes, Axes]:
    """A 1x3 figure whose first panel is each method's success rate on ``group`` (``rate_bars``);
    returns it and its two free panels."""
    fig = Figure(figsize=(11, 3.4))
    ax_rate, ax_b, ax_c = fig.subplots(1, 3)
    rate_bars(ax_rate, [group], {m: [p] for m, p in rates.items()}, {m: [paper_rates[m]] for m in rates})
    ax_rate.set_title(title, fontsize=9)
    return fig, ax_b, ax_c
