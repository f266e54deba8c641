"""What every paper-experiment suite shares: its seed settings, how it is run, what it hands back.

A suite is a module of this package with a draccus config (a :class:`SuiteConfig`) and
``run(cfg, run: SuiteRun) -> SuiteReport``. It writes ``<output_dir>/<suite>/report.md``, its
figures (PNG and SVG) and ``episodes.jsonl`` (one row per episode: seed, method, outcome, timings,
tokens; :mod:`roboassist_vla.eval.episode_rows`).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from roboassist_vla.eval.errors import EvalConfigError

#: The line every symbolic result carries, and the runs it stands in for.
SYMBOLIC = (
    "**Results: symbolic (uncalibrated).** Every number below comes from the symbolic simulator "
    "(`planner/symbolic_episode.py`): the planner, gates, memory and baselines are the real code, "
    "but skill outcomes and durations are the generator's assumed defaults, not measured in physics."
)
PHYSICAL_NOT_RUN = (
    "**not yet run: physical** — the physical runs (the deployment runtime on the walking G1, "
    "n ≥ 20 per method and cell) need the deployment to complete deliveries, which it does not yet "
    "([H]). The calibration of the symbolic simulator from physical runs (per-skill success and duration "
    "distributions measured in physics, n ≥ 1000 calibrated runs checked cell by cell against the "
    "physical intervals) exists for the deployment procedure only (`--suite=calibration`); the cells "
    "below are not calibrated."
)


@dataclass
class SuiteConfig:
    """Seeds of a suite. Attributes:
    episodes: seeds per method (a full run).
    quick_episodes: seeds per method under ``--quick`` (a smoke run).
    seed0: first seed; seeds are ``seed0 .. seed0 + n - 1``, the same for every method (paired).
    """

    episodes: int = 1000
    quick_episodes: int = 100
    seed0: int = 0

    def __post_init__(self) -> None:
        for name in ("episodes", "quick_episodes"):
            if getattr(self, name) < 1:
                raise EvalConfigError(name, getattr(self, name), ">= 1")

    def seeds(self, quick: bool) -> list[int]:
        n = self.quick_episodes if quick else self.episodes
        return list(range(self.seed0, self.seed0 + n))

    def settings(self) -> dict[str, Any]:
        """What a resumed run must share with the rows it reuses: everything but the counts (a full
        run extends a quick one on the same seeds)."""
        out = asdict(self)
        for name in ("episodes", "quick_episodes"):
            out.pop(name)
        return out


@dataclass(frozen=True)
class SuiteRun:
    """How a suite runs: where it writes (``folder`` = ``<output_dir>/<suite>``), worker processes,
    quick or full, the progress bar, and the command line for the report."""

    folder: Path
    workers: int = 1
    quick: bool = False
    progress: bool = True
    command: str = ""


@dataclass
class SuiteReport:
    """What a suite hands back: its markdown, figure files, row count, and one summary line per
    headline result (for the combined report of ``--suite=all``)."""

    suite: str
    markdown: str
    figures: list[str]
    rows: int
    headline: list[str] = field(default_factory=list)


def header(title: str, run: SuiteRun, seeds: list[int], status: list[str]) -> list[str]:
    """The report's first lines: title, command, seeds and the status lines (what kind of result,
    what is not yet run)."""
    lines = [f"# {title}", ""]
    if run.command:
        lines += [f"Command: `{run.command}`", ""]
    lines += [
        f"Seeds {seeds[0]}..{seeds[-1]} ({len(seeds)} per method, the same seeds for every method: "
        f"comparisons are paired){' — quick run' if run.quick else ''}. Rates with 95% Wilson intervals; "
        "the paper's number beside ours with the paper's n.",
        "",
    ]
    for line in status:
        lines += [line, ""]
    return lines


def write_report(run: SuiteRun, lines: list[str]) -> str:
    text = "\n".join(lines).rstrip() + "\n"
    (run.folder / "report.md").write_text(text, encoding="utf-8")
    return text
