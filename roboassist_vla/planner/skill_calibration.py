"""Per-skill outcome and duration distributions measured in physics, for the symbolic simulator.

A calibration file (JSON, ``format`` = :data:`FORMAT`, ``version`` = :data:`VERSION`) holds, per
skill name of the library (``grasp_<class>``, ``navigate``, ``place``, ``handover``, ...), the tries
the deployment runtime made of it: how many, how many succeeded, how many of the failures ended in
an L3 latch (the robot is held for the rest of the run), and the simulated duration in seconds of
every successful and every failed try. :mod:`roboassist_vla.eval.calibration` writes it from
deployment rows; :class:`~roboassist_vla.planner.symbolic_episode.SymbolicEpisodeConfig`'s
``calibration_path`` makes the symbolic simulator draw from it.

A draw (:meth:`SkillStats.draw`) is empirical, with no fitted shape: success with probability
successes / trials, then a duration resampled uniformly from the observed durations of that outcome
(so a skill that fails at its start in 0 s keeps doing so, which a lognormal could not express),
then, for a failure, a latch with probability halted / failures. Only the fields read here are
checked; the writer's other fields (intervals, failure reasons, provenance) are for people.
"""

from __future__ import annotations

import json
import math
import random
from collections.abc import Mapping
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

from roboassist_vla.planner.exceptions import CalibrationFileError

FORMAT = "roboassist.skill_calibration"
VERSION = 1


@dataclass(frozen=True, slots=True)
class SkillDraw:
    """One try's outcome: succeeded, ended in an L3 latch (failures only), duration in seconds."""

    success: bool
    halted: bool
    duration_s: float


@dataclass(frozen=True, slots=True)
class SkillStats:
    """The measured tries of one skill. ``success_s`` / ``failure_s``: simulated seconds of each
    successful / failed try (as many as there were of each); ``halted``: failures that latched L3."""

    trials: int
    successes: int
    halted: int
    success_s: tuple[float, ...]
    failure_s: tuple[float, ...]

    @property
    def failures(self) -> int:
        return self.trials - self.successes

    def draw(self, rng: random.Random) -> SkillDraw:
        """One try drawn from ``rng`` (see the module docstring): 2 or 3 draws of ``rng``."""
        success = rng.random() < self.successes / self.trials
        pool = self.success_s if success else self.failure_s
        duration = pool[rng.randrange(len(pool))]
        halted = not success and rng.random() < self.halted / self.failures
        return SkillDraw(success, halted, duration)

    def as_dict(self) -> dict[str, Any]:
        """The fields :func:`load_skill_calibration` reads, as the file writes them."""
        return {
            "trials": self.trials,
            "successes": self.successes,
            "halted": self.halted,
            "success_s": list(self.success_s),
            "failure_s": list(self.failure_s),
        }


@dataclass(frozen=True)
class SkillCalibration:
    """The skills of one calibration file; ``source`` names the file (for messages and reports)."""

    skills: Mapping[str, SkillStats]
    source: str = ""


def _count(raw: Mapping[str, Any], key: str, low: int, high: int | None, where: str, source: str) -> int:
    value = raw.get(key)
    is_int = isinstance(value, int) and not isinstance(value, bool)
    if not is_int or value < low or (high is not None and value > high):
        bound = f"[{low}, {high}]" if high is not None else f">= {low}"
        raise CalibrationFileError(source, f"{where}.{key}", f"must be an integer in {bound}, got {value!r}")
    return value


def _durations(raw: Mapping[str, Any], key: str, n: int, where: str, source: str) -> tuple[float, ...]:
    value = raw.get(key)
    field = f"{where}.{key}"
    if not isinstance(value, list):
        raise CalibrationFileError(source, field, f"must be a list of seconds, got {type(value).__name__}")
    if len(value) != n:
        raise CalibrationFileError(source, field, f"must hold one duration per try ({n}), got {len(value)}")
    for i, d in enumerate(value):
        if not isinstance(d, int | float) or isinstance(d, bool) or not math.isfinite(d) or d < 0:
            raise CalibrationFileError(source, f"{field}[{i}]", f"must be a finite number >= 0, got {d!r}")
    return tuple(float(d) for d in value)


def parse_skill_calibration(doc: Any, source: str) -> SkillCalibration:
    """The calibration in the parsed JSON ``doc``; :class:`CalibrationFileError` names a bad field."""
    if not isinstance(doc, dict):
        raise CalibrationFileError(source, "(top level)", f"must be a JSON object, got {type(doc).__name__}")
    if doc.get("format") != FORMAT:
        raise CalibrationFileError(source, "format", f"must be {FORMAT!r}, got {doc.get('format')!r}")
    if doc.get("version") != VERSION:
        raise CalibrationFileError(source, "version", f"must be {VERSION}, got {doc.get('version')!r}")
    skills = doc.get("skills")
    if not isinstance(skills, dict) or not skills:
        raise CalibrationFileError(source, "skills", "must be a non-empty object: skill name -> its tries")
    out = {}
    for name, raw in skills.items():
        where = f"skills.{name}"
        if not isinstance(raw, dict):
            raise CalibrationFileError(source, where, f"must be an object, got {type(raw).__name__}")
        trials = _count(raw, "trials", 1, None, where, source)
        successes = _count(raw, "successes", 0, trials, where, source)
        halted = _count(raw, "halted", 0, trials - successes, where, source)
        out[name] = SkillStats(
            trials,
            successes,
            halted,
            _durations(raw, "success_s", successes, where, source),
            _durations(raw, "failure_s", trials - successes, where, source),
        )
    return SkillCalibration(out, source)


def load_skill_calibration(path: Path | str) -> SkillCalibration:
    """The calibration file at ``path``; a missing, unreadable or malformed file is a one-line
    :class:`CalibrationFileError` naming the file and the field."""
    source = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as err:
        raise CalibrationFileError(source, "(file)", f"cannot be read: {err.strerror or err}") from None
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as err:
        raise CalibrationFileError(source, "(file)", f"is not JSON: {err.msg} at line {err.lineno}") from None
    return parse_skill_calibration(doc, source)


@lru_cache(maxsize=8)
def _cached(path: str, mtime_ns: int, size: int) -> SkillCalibration:
    del mtime_ns, size  # the cache key only: an edited file is read again
    return load_skill_calibration(path)


def cached_skill_calibration(path: Path | str) -> SkillCalibration:
    """:func:`load_skill_calibration`, read once per file version (thousands of episodes share it)."""
    try:
        st = Path(path).stat()
    except OSError as err:
        raise CalibrationFileError(str(path), "(file)", f"cannot be read: {err.strerror or err}") from None
    return _cached(str(path), st.st_mtime_ns, st.st_size)
