"""Calibration of the symbolic simulator from physical deployment runs.

Reads the rows of ``bench/deploy.py`` (one JSON object per run: ``seed``, ``success``,
``deliveries`` = [[object, mode, time s], ...], ``skills`` = [[name, start s, end s, outcome,
detail], ...], ...) and writes a calibration file (:mod:`roboassist_vla.planner.skill_calibration`):
per skill name its tries, successes with the 95% Wilson interval, failures that latched L3, the
simulated duration of every successful and every failed try, the failures' most common details, and
the runs' own outcomes (full-procedure success and which objects were delivered), with provenance
(source file and its sha256, rows, seeds, git revision, command).

Which tries count: ``completed`` and ``failed`` ones. Left out (counted under ``excluded``):
``canceled`` tries (the planner interrupted them; the symbolic simulator interrupts by itself) and
failures at dispatch for a precondition or a busy executor (the symbolic simulator checks those
itself, so counting them would charge them twice). A try still running when a run ended is not in
the rows at all. A failure whose detail starts with :data:`LATCH_DETAIL` (the executor's words when
L3 latches) is ``halted``: in a deployment without an operator reset the robot is held from then on.

``python -m roboassist_vla.eval.calibration --rows=outputs/bench/deploy.jsonl
--output=configs/calibration/physical_scripted.json``
"""

from __future__ import annotations

import hashlib
import json
import subprocess
import sys
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import draccus

from roboassist_vla.eval.errors import EvalError
from roboassist_vla.eval.statistics import wilson_interval
from roboassist_vla.paths import REPO_ROOT
from roboassist_vla.planner.skill_calibration import FORMAT, VERSION, SkillStats, parse_skill_calibration

#: The committed calibration from today's scripted-skill deployment runs.
DEFAULT_CALIBRATION = REPO_ROOT / "configs" / "calibration" / "physical_scripted.json"
#: The executor's detail of a skill ended by an L3 latch (runtime/executor.py).
LATCH_DETAIL = "safety: L3 latched"
#: Failure details of tries the symbolic simulator decides by itself (runtime/executor.py's words).
SELF_CHECKED = ("precondition unmet", "executor busy")
COUNTED = ("completed", "failed")


class DeployRowsError(EvalError):
    """A deployment rows file that cannot be read; the message names the line and the field."""

    def __init__(self, source: str, where: str, reason: str) -> None:
        self.source = source
        super().__init__(f"deployment rows {source}: {where}: {reason}")


@dataclass(frozen=True, slots=True)
class SkillTry:
    """One try of one skill in a physical run: name, outcome, simulated seconds, the executor's detail."""

    skill: str
    outcome: str
    duration_s: float
    detail: str


def _check_row(row: Any, line: int, source: str) -> None:
    where = f"line {line}"
    if not isinstance(row, dict):
        raise DeployRowsError(source, where, f"must be a JSON object, got {type(row).__name__}")
    for key, kind in (("seed", int), ("success", bool), ("deliveries", list), ("skills", list)):
        if not isinstance(row.get(key), kind):
            raise DeployRowsError(
                source, f"{where} field {key!r}", f"must be a {kind.__name__}, got {row.get(key)!r}"
            )
    for i, s in enumerate(row["skills"]):
        ok = isinstance(s, list) and len(s) == 5 and isinstance(s[0], str) and isinstance(s[3], str)
        if not ok or not all(isinstance(t, int | float) for t in s[1:3]) or s[2] < s[1]:
            raise DeployRowsError(
                source,
                f"{where} field 'skills[{i}]'",
                f"must be [name, start s, end s >= start, outcome, detail], got {s!r}",
            )
    for i, d in enumerate(row["deliveries"]):
        if not (isinstance(d, list) and d and isinstance(d[0], str)):
            raise DeployRowsError(
                source, f"{where} field 'deliveries[{i}]'", f"must be [object, mode, time s], got {d!r}"
            )


def read_deploy_rows(path: Path) -> list[dict[str, Any]]:
    """The runs of a ``bench/deploy.py`` rows file, each checked for the fields calibration reads."""
    source = str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as err:
        raise DeployRowsError(source, "(file)", f"cannot be read: {err.strerror or err}") from None
    rows = []
    for line, raw in enumerate(text.splitlines(), start=1):
        if not raw.strip():
            continue
        try:
            row = json.loads(raw)
        except json.JSONDecodeError as err:
            raise DeployRowsError(source, f"line {line}", f"is not JSON: {err.msg}") from None
        _check_row(row, line, source)
        rows.append(row)
    if not rows:
        raise DeployRowsError(source, "(file)", "holds no runs")
    seeds = [r["seed"] for r in rows]
    if len(set(seeds)) != len(seeds):
        twice = sorted(s for s, n in Counter(seeds).items() if n > 1)
        raise DeployRowsError(
            source, "field 'seed'", f"seeds {twice} appear twice (rows of several runs mixed?)"
        )
    return rows


def skill_tries(rows: Sequence[Mapping[str, Any]]) -> list[SkillTry]:
    """Every try of every run, in run order."""
    return [SkillTry(s[0], s[3], float(s[2]) - float(s[1]), str(s[4])) for r in rows for s in r["skills"]]


def counted(t: SkillTry) -> bool:
    """Whether a try calibrates its skill (see the module docstring)."""
    return t.outcome in COUNTED and not (t.outcome == "failed" and t.detail.startswith(SELF_CHECKED))


def reason(detail: str) -> str:
    """A failure detail's words before its first number or colon-separated particulars."""
    head = detail.split(":")[0] if detail.startswith(("safety", "start failed", *SELF_CHECKED)) else detail
    words = []
    for w in head.split():
        if any(c.isdigit() for c in w):
            break
        words.append(w)
    return " ".join(words).rstrip(" (,;") or detail


def skill_section(tries: Sequence[SkillTry]) -> dict[str, dict[str, Any]]:
    """Per skill name: the fields the simulator reads (:meth:`SkillStats.as_dict`) and, for people,
    the success rate with its Wilson interval, the failures' reasons and the tries left out."""
    out: dict[str, dict[str, Any]] = {}
    for name in sorted({t.skill for t in tries}):
        mine = [t for t in tries if t.skill == name]
        used = [t for t in mine if counted(t)]
        excluded = Counter(
            t.outcome if t.outcome != "failed" else reason(t.detail) for t in mine if not counted(t)
        )
        if not used:
            continue  # nothing to draw from: the simulator keeps its built-in values for this skill
        ok = [t for t in used if t.outcome == "completed"]
        bad = [t for t in used if t.outcome == "failed"]
        stats = SkillStats(
            len(used),
            len(ok),
            sum(t.detail.startswith(LATCH_DETAIL) for t in bad),
            tuple(round(t.duration_s, 3) for t in ok),
            tuple(round(t.duration_s, 3) for t in bad),
        )
        p = wilson_interval(stats.successes, stats.trials)
        out[name] = {
            **stats.as_dict(),
            "success_rate": round(p.rate, 4),
            "wilson95": [round(p.low, 4), round(p.high, 4)],
            "failure_reasons": dict(Counter(reason(t.detail) for t in bad).most_common()),
            "excluded": dict(excluded),
        }
    return out


def run_section(rows: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """The physical runs' own outcomes: full-procedure success, runs that latched L3 (held from then
    on) and, per object, the runs that delivered it (the cells the calibrated simulator is checked
    against; an object no run delivered is absent: 0)."""
    objects = sorted({d[0] for r in rows for d in r["deliveries"]})
    return {
        "runs": len(rows),
        "success": sum(bool(r["success"]) for r in rows),
        "any_delivery": sum(bool(r["deliveries"]) for r in rows),
        "latched": sum(bool(r.get("latches")) for r in rows),
        "delivered": {o: sum(any(d[0] == o for d in r["deliveries"]) for r in rows) for o in objects},
        "sources": sorted({str(r.get("source", "")) for r in rows}),
    }


def _git(*args: str) -> str:
    done = subprocess.run(
        ["git", *args], cwd=REPO_ROOT, capture_output=True, text=True, check=True, timeout=10
    )
    return done.stdout.strip()


def git_revision() -> str:
    """The checkout's commit (``+dirty`` with uncommitted changes to tracked files), or ``unknown``."""
    try:
        rev, dirty = _git("rev-parse", "HEAD"), _git("status", "--porcelain", "--untracked-files=no")
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return rev + ("+dirty" if dirty else "")


def build_calibration(rows_path: Path, command: str, method: str = "roboassist") -> dict[str, Any]:
    """The calibration document of the runs in ``rows_path`` (see the module docstring); ``method``:
    the planner method they ran (the rows do not say; ``bench/deploy.py``'s default is roboassist)."""
    rows = read_deploy_rows(rows_path)
    doc = {
        "format": FORMAT,
        "version": VERSION,
        "duration_model": "empirical: a try's duration is resampled from the observed ones of its outcome",
        "provenance": {
            "source": str(rows_path),
            "sha256": hashlib.sha256(rows_path.read_bytes()).hexdigest(),
            "rows": len(rows),
            "seeds": sorted(r["seed"] for r in rows),
            "git_revision": git_revision(),
            "command": command,
            "created_utc": datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
        },
        "physical_runs": {"method": method, **run_section(rows)},
        "skills": skill_section(skill_tries(rows)),
    }
    parse_skill_calibration(doc, str(rows_path))  # what the simulator will read must parse
    return doc


def write_calibration(doc: Mapping[str, Any], path: Path) -> Path:
    """``doc`` as indented JSON at ``path`` (parent folders made)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
    return path


@dataclass
class CalibrateConfig:
    """``rows``: a ``bench/deploy.py`` rows file; ``output``: the calibration file to write;
    ``method``: the planner method the rows ran (``bench/deploy.py --deploy.method``)."""

    rows: Path = Path("outputs/bench/deploy.jsonl")
    output: Path = field(default_factory=lambda: DEFAULT_CALIBRATION)
    method: str = "roboassist"


def main(argv: Sequence[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    cfg = draccus.parse(CalibrateConfig, args=args)
    command = " ".join(["python -m roboassist_vla.eval.calibration", *args])
    try:
        doc = build_calibration(cfg.rows, command, cfg.method)
    except EvalError as err:
        print(f"calibration: error: {err}", file=sys.stderr)
        return 1
    write_calibration(doc, cfg.output)
    for name, s in doc["skills"].items():
        print(f"{name:28s} {s['successes']:3d}/{s['trials']:<3d} halted {s['halted']}")
    print(f"-> {cfg.output}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
