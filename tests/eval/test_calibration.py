"""Calibration from physical deployment rows (three real rows of ``bench/deploy.py``) and the
``calibration`` suite that checks the calibrated symbolic simulator against them."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pytest

from roboassist_vla.cli import main as cli_main
from roboassist_vla.eval.calibration import DEFAULT_CALIBRATION, DeployRowsError, build_calibration
from roboassist_vla.planner.skill_calibration import load_skill_calibration
from roboassist_vla.scripts.eval import main as eval_main

# Seeds 0, 1 and 6 of outputs/bench/deploy.jsonl (session 10): a gauze delivery, an L3 latch in a
# handover, and a place that cannot start.
FIXTURE = Path(__file__).parent / "fixtures" / "deploy_3runs.jsonl"


def test_counts_durations_and_provenance_from_the_rows():
    doc = build_calibration(FIXTURE, "test")
    skills = doc["skills"]
    expected = {  # (trials, successes, halted), counted by hand from the three rows
        "grasp_surgical_instrument": (5, 1, 0),
        "grasp_gauze": (4, 2, 0),
        "navigate": (3, 2, 0),
        "handover": (2, 1, 1),
        "place": (1, 0, 0),
    }
    assert {k: (v["trials"], v["successes"], v["halted"]) for k, v in skills.items()} == expected
    assert skills["handover"]["success_s"] == [25.5]
    assert skills["handover"]["failure_s"] == [30.54]
    assert skills["place"]["failure_s"] == [0.0] and skills["place"]["failure_reasons"] == {"start failed": 1}
    assert skills["navigate"]["wilson95"][0] < 2 / 3 < skills["navigate"]["wilson95"][1]
    assert doc["physical_runs"] == {
        "method": "roboassist",
        "runs": 3,
        "success": 0,
        "any_delivery": 1,
        "latched": 1,
        "delivered": {"gauze": 1},
        "sources": ["scripted"],
    }
    prov = doc["provenance"]
    assert prov["seeds"] == [0, 1, 6] and prov["rows"] == 3 and prov["command"] == "test"
    assert prov["sha256"] == hashlib.sha256(FIXTURE.read_bytes()).hexdigest()


def test_canceled_and_self_checked_tries_are_left_out(tmp_path):
    row = json.loads(FIXTURE.read_text().splitlines()[0])
    row["skills"] += [
        ["handover", 160.0, 161.0, "canceled", "interrupted: order update"],
        ["handover", 161.0, 161.0, "failed", "precondition unmet: holding(right, gauze)"],
    ]
    path = tmp_path / "rows.jsonl"
    path.write_text(json.dumps(row) + "\n")
    handover = build_calibration(path, "test")["skills"]["handover"]
    assert (handover["trials"], handover["successes"]) == (1, 1)
    assert handover["excluded"] == {"canceled": 1, "precondition unmet": 1}


@pytest.mark.parametrize(
    ("text", "named"),
    [
        ("", "holds no runs"),
        ("{oops\n", "line 1: is not JSON"),
        ('{"seed": 0, "success": false, "deliveries": [], "skills": [["grasp_gauze", 5, 1, "failed", ""]]}\n',
         "line 1 field 'skills[0]'"),
        ('{"seed": "0", "success": false, "deliveries": [], "skills": []}\n', "line 1 field 'seed'"),
    ],
)  # fmt: skip
def test_bad_rows_are_one_line_naming_the_line_and_field(tmp_path, text, named):
    path = tmp_path / "rows.jsonl"
    path.write_text(text)
    with pytest.raises(DeployRowsError, match=named.replace("[", r"\[").replace("]", r"\]")):
        build_calibration(path, "test")


def test_two_rows_of_one_seed_are_refused(tmp_path):
    line = FIXTURE.read_text().splitlines()[0]
    path = tmp_path / "rows.jsonl"
    path.write_text(f"{line}\n{line}\n")
    with pytest.raises(DeployRowsError, match="seeds \\[0\\] appear twice"):
        build_calibration(path, "test")


def test_the_committed_calibration_parses():
    calibration = load_skill_calibration(DEFAULT_CALIBRATION)
    assert {"navigate", "handover", "grasp_gauze", "grasp_surgical_instrument"} <= set(calibration.skills)


def test_suite_rebuilds_the_calibration_runs_and_reports_cell_by_cell(tmp_path):
    args = ["--suite=calibration", f"--output_dir={tmp_path}", "--workers=1", "--progress=false"]
    assert eval_main([*args, f"--calibration.rows={FIXTURE}", "--calibration.episodes=3"]) == 0
    folder = tmp_path / "calibration"
    rows = [json.loads(x) for x in (folder / "episodes.jsonl").read_text().splitlines()]
    assert [r["seed"] for r in rows] == [0, 1, 2]
    assert all(r["objects"] == ["surgical_instrument", "gauze"] and r["budget_s"] == 171.0 for r in rows)
    assert all(r["uncalibrated_skills"] == [] for r in rows)
    assert load_skill_calibration(folder / "calibration.json").skills["handover"].halted == 1
    report = (folder / "report.md").read_text()
    assert "symbolic (calibrated from physics)" in report
    cells = (
        "full procedure success",
        "surgical_instrument delivered",
        "gauze delivered",
        "robot held by an L3 latch",
    )
    for name in cells:
        line = next(x for x in report.splitlines() if x.startswith(f"| {name} |"))
        assert "/3 = " in line and ("inside" in line or "outside" in line)
    assert (folder / "calibration.png").stat().st_size > 5000


def test_another_method_than_the_physical_runs_is_refused(tmp_path, capsys):
    argv = ["eval", "--suite=calibration", "--calibration.deploy.method=fsm", f"--output_dir={tmp_path}"]
    assert cli_main(argv) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "calibration.deploy.method='fsm'" in err[0] and "'roboassist'" in err[0]


def test_a_bad_calibration_file_is_one_line_naming_the_field(tmp_path, capsys):
    doc = json.loads(DEFAULT_CALIBRATION.read_text())
    doc["skills"]["handover"]["successes"] = -1
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(doc))
    argv = [
        "eval",
        "--suite=calibration",
        f"--calibration.calibration_path={bad}",
        f"--output_dir={tmp_path}",
    ]
    assert cli_main(argv) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("roboassist eval: error: ")
    assert "'skills.handover.successes'" in err[0] and str(bad) in err[0]
