"""``calibration``: the symbolic simulator calibrated from physical deployment runs, checked against them.

The physical runs are ``bench/deploy.py``'s: the deployment runtime on the walking G1 with scripted
skills, the deployment procedure of :class:`~roboassist_vla.runtime.deployment_config.DeploymentConfig`
(the paper's example: minor excision restricted to the surgical instrument and the gauze, both
gated by disinfection, stage durations x0.3, one request-order update, RoboAssist). Their per-skill
tries are a calibration file (:mod:`roboassist_vla.eval.calibration`); this suite runs the same
procedure n >= 1000 times in the symbolic simulator with every skill drawn from that file
(:mod:`roboassist_vla.planner.skill_calibration`) and reports, cell by cell (full-procedure
success, each object delivered, any delivery), the calibrated rate beside the physical runs' Wilson
interval and whether it falls inside.

The symbolic replica of a deployment: the same planner method and skill library (the deployment's
``make_method``: the right hand only), the same restricted and scaled procedure, the same surgeon
draws per seed (``SurgeonConfig.episode_config``: symbolic seeds 0-19 face the surgeon of the
physical seeds 0-19), the robot's start at the sterile table, the deployment's task budget
(``budget_rule="nominal"``), its decision rate as the tick, planning calls charged their measured
wall time (the deployment's planner runs between physics steps), no object relocations, no chatter,
the workflow file's own phrases.
"""

from __future__ import annotations

import hashlib
import json
import statistics
import time
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from functools import partial
from pathlib import Path
from typing import Any

from matplotlib.figure import Figure

from roboassist_vla.eval.calibration import DEFAULT_CALIBRATION, build_calibration, write_calibration
from roboassist_vla.eval.episode_rows import run_rows
from roboassist_vla.eval.errors import EvalConfigError
from roboassist_vla.eval.figures import rate_bars, save_figure
from roboassist_vla.eval.planner_benchmark import FSM, FULL, REACTIVE, RESIDUAL
from roboassist_vla.eval.statistics import Proportion, wilson_interval
from roboassist_vla.eval.suites.base import SuiteConfig, SuiteReport, SuiteRun, header, write_report
from roboassist_vla.eval.suites.tables import cell
from roboassist_vla.planner.latency_model import LLMLatencyModel
from roboassist_vla.planner.skill_calibration import load_skill_calibration
from roboassist_vla.planner.symbolic_episode import SymbolicEpisodeConfig, run_episode
from roboassist_vla.planner.vocabulary import STERILE_TABLE
from roboassist_vla.planner.workflow_knowledge import WorkflowKnowledge
from roboassist_vla.runtime.deployment import deployment_procedure, make_method
from roboassist_vla.runtime.deployment_config import DeploymentConfig, RerunConfig

NAME = "calibration"
#: Where a deployment's robot starts: the workflow env places it at the sterile table's work station
#: (every physical run's first try is a grasp at t = 0, with no navigation before it).
DEPLOY_ROBOT_START = STERILE_TABLE
Row = Mapping[str, Any]
#: The deployment's method names → the benchmark's labels (rows carry the label).
LABELS = {"roboassist": RESIDUAL, "fullreplan": FULL, "reactive": REACTIVE, "fsm": FSM}
CALIBRATED = (
    "**Results: symbolic (calibrated from physics).** The planner, gates, memory and the surgeon's "
    "seeded draws are the real code; every skill's outcome, duration and L3 latch are drawn from the "
    "tries measured in the physical runs below (empirical resampling: success with the measured "
    "rate, then one of the observed durations of that outcome), not from the generator's defaults."
)
IN_SAMPLE = (
    "**In-sample check.** The calibration and the physical intervals come from the same runs, so "
    "agreement shows that per-skill rates and durations, put through the planner, reproduce the "
    "procedure-level outcomes; it is not a held-out prediction."
)


@dataclass
class CalibrationSuiteConfig(SuiteConfig):
    """The calibrated symbolic replica of the physical deployment runs. Attributes (beside the seeds):
    deploy: the deployment settings the physical runs used (``bench/deploy.py``'s defaults;
        ``--calibration.deploy.method=fsm`` ...): procedure, objects, method, surgeon, budget.
    calibration_path: the calibration file the symbolic runs draw from (default: the committed
        ``configs/calibration/physical_scripted.json``).
    rows: physical rows of ``bench/deploy.py``; given, the calibration is rebuilt from them into
        ``<output_dir>/calibration/calibration.json`` and used instead of ``calibration_path``.
    """

    quick_episodes: int = 100
    deploy: DeploymentConfig = field(
        default_factory=lambda: DeploymentConfig(rerun=RerunConfig(enabled=False))
    )
    calibration_path: Path = DEFAULT_CALIBRATION
    rows: Path | None = None

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.deploy.method not in LABELS:
            raise EvalConfigError("calibration.deploy.method", self.deploy.method, f"one of {list(LABELS)}")


def episode_config(deploy: DeploymentConfig, calibration: Path) -> SymbolicEpisodeConfig:
    """The symbolic episode settings that replicate ``deploy`` with skills drawn from ``calibration``
    (the module docstring lists what is matched)."""
    return replace(
        deploy.surgeon.episode_config(),
        procedure_id=deploy.procedure,
        p_relocation=0.0,
        p_chatter=0.0,
        paraphrase=False,
        robot_start=DEPLOY_ROBOT_START,
        budget_rule="nominal",
        budget_per_need_s=deploy.budget_per_need_s,
        tick_s=1.0 / deploy.decision_hz,
        latency=LLMLatencyModel(source="measured"),
        calibration_path=calibration,
    )


def calibrated_row(
    episode: SymbolicEpisodeConfig, deploy: DeploymentConfig, method: str, seed: int
) -> dict[str, Any]:
    """``deploy``'s method on ``seed``'s calibrated symbolic episode, as a row: outcome, required
    and delivered objects, simulated end time and budget, when L3 held the robot, every skill try
    (skill, outcome, seconds), the skills drawn from built-in values."""
    del method  # the label of deploy.method (the job key); the method itself comes from ``deploy``
    procedure = deployment_procedure(deploy)
    t0 = time.perf_counter()
    r = run_episode(make_method(deploy, procedure), seed, episode, WorkflowKnowledge((procedure,)))
    wall = time.perf_counter() - t0
    obj_of = {n.need_id: n.obj for n in procedure.needs}
    return {
        "procedure": r.procedure,
        "success": r.success,
        "failure": r.failure,
        "objects": [n.obj for n in procedure.needs],
        "delivered_objects": [obj_of[d] for d in r.deliveries],
        "delivered": len(r.deliveries),
        "end_time_s": r.end_time,
        "budget_s": r.budget_s,
        "held_since_s": r.held_since,
        "skill_tries": [[s, outcome, round(end - start, 3)] for s, outcome, start, end in r.skill_tries],
        "uncalibrated_skills": list(r.uncalibrated_skills),
        "wall_s": wall,
    }


@dataclass(frozen=True)
class Cell:
    """One procedure-level outcome: physical and calibrated rates, and the verdict."""

    name: str
    physical: Proportion
    calibrated: Proportion

    @property
    def inside(self) -> bool:
        return self.physical.low <= self.calibrated.rate <= self.physical.high

    @property
    def verdict(self) -> str:
        return "inside" if self.inside else "**outside**"


def cells(
    physical: Mapping[str, Any], rows: Sequence[Mapping[str, Any]], objects: Sequence[str]
) -> list[Cell]:
    """Full-procedure success, each required object delivered, any delivery, runs held by an L3
    latch: physical vs calibrated."""
    n_phys, n = int(physical["runs"]), len(rows)
    delivered = physical.get("delivered", {})
    out = [
        Cell(
            "full procedure success",
            wilson_interval(physical["success"], n_phys),
            wilson_interval(sum(bool(r["success"]) for r in rows), n),
        )
    ]
    for o in objects:
        out.append(
            Cell(
                f"{o} delivered",
                wilson_interval(int(delivered.get(o, 0)), n_phys),
                wilson_interval(sum(o in r["delivered_objects"] for r in rows), n),
            )
        )
    out.append(
        Cell(
            "at least one delivery",
            wilson_interval(physical["any_delivery"], n_phys),
            wilson_interval(sum(bool(r["delivered_objects"]) for r in rows), n),
        )
    )
    if "latched" in physical:
        out.append(
            Cell(
                "robot held by an L3 latch",
                wilson_interval(physical["latched"], n_phys),
                wilson_interval(sum(r["held_since_s"] is not None for r in rows), n),
            )
        )
    return out


def _median(xs: Sequence[float]) -> str:
    return f"{statistics.median(xs):.1f}" if xs else "–"


def skill_lines(
    skills: Mapping[str, Mapping[str, Any]], runs: int, rows: Sequence[Mapping[str, Any]]
) -> list[str]:
    """Per skill: the physical tries (per run, success, L3 latches, median durations, main failure)
    beside the calibrated runs' tries of it (per run, success): where the planner tried a skill more
    or less often than in physics, the procedure-level cells differ for that reason."""
    sym: dict[str, list[str]] = {}
    for r in rows:
        for s, outcome, _ in r["skill_tries"]:
            sym.setdefault(s, []).append(outcome)
    lines = [
        "| skill | physical tries/run | physical success [95% Wilson] | L3 latches | median s (ok / failed) "
        "| main physical failure | calibrated tries/run | calibrated success |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name in sorted(set(skills) | set(sym)):
        s = skills.get(name)
        mine = [o for o in sym.get(name, []) if o != "canceled"]
        calibrated = cell(wilson_interval(mine.count("completed"), len(mine))) if mine else "–"
        per_run = f"{len(sym.get(name, [])) / max(len(rows), 1):.2f}"
        if s is None:
            lines.append(f"| {name} | 0 | not calibrated (built-in) | – | – | – | {per_run} | {calibrated} |")
            continue
        reasons = s.get("failure_reasons") or {}
        main = next(iter(reasons), "–")
        lines.append(
            f"| {name} | {s['trials'] / runs:.2f} | {cell(wilson_interval(s['successes'], s['trials']))} "
            f"| {s['halted']} | {_median(s['success_s'])} / {_median(s['failure_s'])} | {main} "
            f"| {per_run} | {calibrated} |"
        )
    return lines


def _calibration_file(cfg: CalibrationSuiteConfig, ctx: SuiteRun) -> Path:
    """The file the runs draw from: rebuilt from ``cfg.rows`` into the suite's folder, else
    ``cfg.calibration_path`` (checked now, so a bad file is one line before any episode)."""
    ctx.folder.mkdir(parents=True, exist_ok=True)
    if cfg.rows is not None:
        return write_calibration(
            build_calibration(cfg.rows, ctx.command, cfg.deploy.method), ctx.folder / "calibration.json"
        )
    load_skill_calibration(cfg.calibration_path)
    return cfg.calibration_path


def source_lines(
    cfg: CalibrationSuiteConfig, doc: Mapping[str, Any], path: Path, rows: Sequence[Row]
) -> list[str]:
    """What was run and what it was calibrated from (procedure, file, physical rows' provenance)."""
    prov, physical = doc.get("provenance", {}), doc["physical_runs"]
    d = cfg.deploy
    budget = rows[0]["budget_s"] if rows else float("nan")
    return [
        "## Procedure and calibration",
        "",
        f"- Procedure: `{d.procedure}` restricted to {', '.join(d.objects)}, stage durations "
        f"x{d.surgeon.time_scale}, order update {d.surgeon.order_update}, budget {budget:.0f} s; method "
        f"{LABELS[d.method]} with the deployment's skill library.",
        f"- Calibration file: `{path}` (format {doc.get('format')} v{doc.get('version')}; durations: "
        f"{doc.get('duration_model', '?')}).",
        f"- Physical runs: {physical['runs']} rows of `{prov.get('source', '?')}` (sha256 "
        f"`{str(prov.get('sha256', '?'))[:16]}…`, seeds {_span(prov.get('seeds', []))}, skill source "
        f"{', '.join(physical.get('sources', [])) or '?'}, git {prov.get('git_revision', '?')}), "
        f"calibrated by `{prov.get('command', '?')}`.",
    ]


def cell_lines(table: Sequence[Cell]) -> list[str]:
    """The cell-by-cell table and its verdict."""
    n_phys, n = table[0].physical.trials, table[0].calibrated.trials
    lines = [
        f"## Cell by cell: calibrated symbolic (n={n}) inside the physical interval (n={n_phys})?",
        "",
        f"| cell | physical, n={n_phys} [95% Wilson] | calibrated symbolic, n={n} [95% Wilson] | inside |",
        "|---|---|---|---|",
    ]
    for c in table:
        lines.append(f"| {c.name} | {cell(c.physical)} | {cell(c.calibrated)} | {c.verdict} |")
    outside = [c.name for c in table if not c.inside]
    verdict = (
        "Every cell is inside."
        if not outside
        else f"Outside: {', '.join(outside)}: the calibrated simulator does not reproduce these."
    )
    return [
        *lines,
        "",
        f"A cell is *inside* when the calibrated rate lies in the physical 95% interval. {verdict}",
    ]


def how_it_ended(row: Row) -> str:
    """A calibrated run's end in a few words (the failure line's details dropped)."""
    if row["success"]:
        return "success"
    if row["held_since_s"] is not None:
        return "held by an L3 latch until the budget ran out (as the deployment, no operator reset)"
    if "agent aborted" in row["failure"]:
        return "the agent gave up (a requirement's retries spent)"
    return row["failure"].split("(")[0].split(":")[0].strip()


def note_lines(label: str, rows: Sequence[Row]) -> list[str]:
    """Latched runs, skills drawn from built-in values, failures, and what the replica leaves out."""
    uncal = Counter(s for r in rows for s in r["uncalibrated_skills"])
    drawn = (
        "Skills drawn from the built-in values (not in the file): "
        + ", ".join(f"{s} in {k} runs" for s, k in uncal.most_common())
        if uncal
        else "Every skill tried was drawn from the calibration file."
    )
    ends = Counter(how_it_ended(r) for r in rows)
    return [
        "",
        drawn,
        "",
        f"## How the calibrated runs ended ({label})",
        "",
        *(f"- {k}: {v}/{len(rows)}" for k, v in ends.most_common()),
        "",
        "## What the symbolic replica does not model",
        "",
        "- Tries are independent: a failed grasp in physics may leave the object displaced or the base "
        "off its station, so the next try is harder; here every try is a fresh draw.",
        "- Perception is symbolic (the physical runs perceive the object sites with the cameras); the "
        "base is where the last completed navigation left it.",
        "- A try still running when a physical run ended is not in its rows, so long tries near the "
        "budget are under-represented in the durations.",
    ]


def figure(table: Sequence[Cell], title: str, folder: Path) -> list[str]:
    """Grouped bars: each cell's physical and calibrated rate with Wilson whiskers."""
    fig = Figure(figsize=(max(6.0, 1.6 * len(table) + 2.0), 3.4))
    series = {
        f"physical (n={table[0].physical.trials})": [c.physical for c in table],
        f"calibrated symbolic (n={table[0].calibrated.trials})": [c.calibrated for c in table],
    }
    ax = fig.subplots()
    rate_bars(ax, [c.name.replace("_", " ") for c in table], series)
    ax.set_ylabel("rate, % (95% Wilson)")
    ax.legend(fontsize=7, loc="upper left")  # below the axes it would cover the rotated cell names
    fig.suptitle(title, fontsize=9)
    return save_figure(fig, folder, NAME)


def run(cfg: CalibrationSuiteConfig, ctx: SuiteRun) -> SuiteReport:
    path = _calibration_file(cfg, ctx)
    raw = path.read_bytes()
    doc = json.loads(raw)
    physical = doc.get("physical_runs")
    if not isinstance(physical, dict) or not isinstance(physical.get("runs"), int) or physical["runs"] < 1:
        raise EvalConfigError(
            "calibration.calibration_path", str(path), "a file with a 'physical_runs' section"
        )
    if physical.get("method", cfg.deploy.method) != cfg.deploy.method:
        raise EvalConfigError(
            "calibration.deploy.method",
            cfg.deploy.method,
            f"{physical['method']!r}, the method of the physical runs in {path} (compare a method with "
            "its own runs: --calibration.rows=<its bench/deploy.py rows>)",
        )
    label = LABELS[cfg.deploy.method]
    seeds = cfg.seeds(ctx.quick)
    settings = {"suite": NAME, **cfg.settings(), "calibration_sha256": hashlib.sha256(raw).hexdigest()}
    work = partial(calibrated_row, episode_config(cfg.deploy, path), cfg.deploy)
    rows = run_rows(ctx.folder, settings, [(label, s) for s in seeds], work, ctx.workers, ctx.progress, NAME)
    table = cells(physical, rows, rows[0]["objects"])

    title = "Calibrated symbolic simulator vs the physical deployment runs"
    lines = header(title, ctx, seeds, [CALIBRATED, IN_SAMPLE])
    lines += [*source_lines(cfg, doc, path, rows), "", *cell_lines(table)]
    lines += ["", "## Per skill: physical tries and the calibrated runs' tries", ""]
    lines += skill_lines(doc.get("skills", {}), physical["runs"], rows)
    lines += note_lines(label, rows)
    figures = figure(table, f"{cfg.deploy.procedure}: physical vs calibrated symbolic ({label})", ctx.folder)
    lines += ["", f"Figure: `{NAME}.png` / `{NAME}.svg`."]
    headline = [
        f"{c.name}: physical {c.physical.successes}/{c.physical.trials}, "
        f"calibrated {100 * c.calibrated.rate:.1f}% ({'inside' if c.inside else 'outside'})"
        for c in table
    ]
    return SuiteReport(NAME, write_report(ctx, lines), figures, len(rows), headline)


def _span(seeds: Sequence[int]) -> str:
    if not seeds:
        return "?"
    contiguous = list(seeds) == list(range(min(seeds), max(seeds) + 1))
    return f"{min(seeds)}-{max(seeds)}" if contiguous else ", ".join(map(str, seeds))
