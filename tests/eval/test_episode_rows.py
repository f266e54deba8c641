"""Resumable episode rows: an interrupted run continues from the rows it wrote, nothing twice."""

from __future__ import annotations

import json
from functools import partial

import pytest

from roboassist_vla.eval.episode_rows import read_rows, run_rows
from roboassist_vla.eval.errors import EvalConfigError
from roboassist_vla.eval.suites.single_object import SingleObjectConfig
from roboassist_vla.eval.suites.symbolic_rows import setup, symbolic_row

JOBS = [(m, s) for m in ("a", "b") for s in range(3)]


class Counting:
    """A job runner that counts its calls and can be interrupted after ``stop_after`` of them."""

    def __init__(self, stop_after: int | None = None) -> None:
        self.calls: list[tuple[str, int]] = []
        self.stop_after = stop_after

    def __call__(self, method: str, seed: int) -> dict:
        if self.stop_after is not None and len(self.calls) == self.stop_after:
            raise KeyboardInterrupt
        self.calls.append((method, seed))
        return {"success": seed % 2 == 0}


def test_an_interrupted_run_resumes_without_repeating_rows(tmp_path):
    first = Counting(stop_after=2)
    with pytest.raises(KeyboardInterrupt):
        run_rows(tmp_path, {"x": 1}, JOBS, first, progress=False)
    assert len(read_rows(tmp_path / "episodes.jsonl")) == 2
    second = Counting()
    rows = run_rows(tmp_path, {"x": 1}, JOBS, second, progress=False)
    assert second.calls == JOBS[2:]  # only the pairs the file did not hold
    assert [(r["method"], r["seed"]) for r in rows] == JOBS
    assert len((tmp_path / "episodes.jsonl").read_text().splitlines()) == len(JOBS)
    assert run_rows(tmp_path, {"x": 1}, JOBS, Counting(stop_after=0), progress=False) == rows


def test_a_row_cut_off_mid_write_is_dropped_and_rerun(tmp_path):
    run_rows(tmp_path, {}, JOBS[:2], Counting(), progress=False)
    path = tmp_path / "episodes.jsonl"
    path.write_text(path.read_text() + '{"method": "b", "se')  # a kill during the third write
    again = Counting()
    run_rows(tmp_path, {}, JOBS[:3], again, progress=False)
    assert again.calls == [JOBS[2]]
    assert [json.loads(x)["seed"] for x in path.read_text().splitlines()] == [0, 1, 2]


def test_rows_of_other_settings_are_refused_not_mixed(tmp_path):
    run_rows(tmp_path / "s", {"procedure_id": ""}, JOBS[:1], Counting(), progress=False)
    with pytest.raises(EvalConfigError, match=r"output_dir=.*procedure_id"):
        run_rows(tmp_path / "s", {"procedure_id": "minor_excision"}, JOBS[:1], Counting(), progress=False)


def test_worker_processes_give_the_same_rows_as_one_process(tmp_path):
    work = partial(symbolic_row, setup("single_object", SingleObjectConfig()))
    jobs = [("Scripted FSM", s) for s in range(4)]
    one = run_rows(tmp_path / "one", {}, jobs, work, workers=1, progress=False)
    two = run_rows(tmp_path / "two", {}, jobs, work, workers=2, progress=False)
    drop = {"wall_s"}  # the only field that depends on the machine
    assert [{k: v for k, v in r.items() if k not in drop} for r in one] == [
        {k: v for k, v in r.items() if k not in drop} for r in two
    ]
