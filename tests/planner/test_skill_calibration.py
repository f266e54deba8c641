"""The symbolic simulator with a skill calibration file: outcomes and durations come from the file,
a latch holds the robot, the same seed gives the same episode, a bad file is one line naming its field."""

from __future__ import annotations

import json
import random
from dataclasses import replace
from pathlib import Path

import pytest

from roboassist_vla.planner.agent_step import RoboAssistAgent
from roboassist_vla.planner.exceptions import CalibrationFileError
from roboassist_vla.planner.skill_calibration import FORMAT, VERSION, SkillStats, load_skill_calibration
from roboassist_vla.planner.symbolic_episode import SymbolicEpisodeConfig, run_episode
from roboassist_vla.planner.workflow_knowledge import default_workflow

WF = default_workflow()
PROCEDURE = WF.procedure("minor_excision")
SKILLS = ("navigate", "place", "handover", *(f"grasp_{n.obj}" for n in PROCEDURE.needs))


def stats(trials: int, successes: int, halted: int = 0, ok_s: float = 5.0, bad_s: float = 3.0) -> dict:
    return SkillStats(
        trials, successes, halted, (ok_s,) * successes, (bad_s,) * (trials - successes)
    ).as_dict()


def write(path: Path, skills: dict) -> Path:
    path.write_text(json.dumps({"format": FORMAT, "version": VERSION, "skills": skills}))
    return path


def episode(path: Path, seed: int):
    cfg = SymbolicEpisodeConfig(
        procedure_id=PROCEDURE.procedure_id, calibration_path=path, budget_per_need_s=60.0
    )
    return run_episode(RoboAssistAgent(PROCEDURE), seed, cfg, WF)


def tries_of(result, skill: str) -> list[str]:
    return [outcome for s, outcome, _, _ in result.skill_tries if s == skill]


def test_success_zero_never_completes_that_skill_and_one_always_does(tmp_path):
    skills = {name: stats(4, 4) for name in SKILLS}
    always = write(tmp_path / "always.json", skills)
    never = write(tmp_path / "never.json", {**skills, "grasp_gauze": stats(3, 0)})
    for seed in range(6):
        ok = episode(always, seed)
        assert ok.skill_tries and all(o != "failed" for _, o, _, _ in ok.skill_tries)
        assert ok.uncalibrated_skills == ()
        bad = episode(never, seed)
        assert "failed" in tries_of(bad, "grasp_gauze") and "completed" not in tries_of(bad, "grasp_gauze")
        assert not bad.success and not any("gauze" in d for d in bad.deliveries)


def test_durations_come_from_the_file(tmp_path):
    path = write(tmp_path / "c.json", {name: stats(2, 2, ok_s=7.25) for name in SKILLS})
    r = episode(path, 3)
    completed = [end - start for _, o, start, end in r.skill_tries if o == "completed"]
    assert completed and all(d == pytest.approx(7.25) for d in completed)


def test_a_latching_failure_holds_the_robot_for_the_rest_of_the_episode(tmp_path):
    skills = {name: stats(2, 2) for name in SKILLS}
    path = write(tmp_path / "c.json", {**skills, "handover": stats(2, 0, halted=2)})
    r = episode(path, 0)
    assert r.held_since is not None and not r.success
    assert tries_of(r, "handover") == ["failed"]
    assert all(start < r.held_since for _, _, start, _ in r.skill_tries)  # nothing moves after the latch
    assert "L3 latch" in r.failure


def outcome(r) -> tuple:
    """What an episode did (the measured planner wall times aside)."""
    return r.success, r.failure, r.end_time, r.deliveries, r.skill_tries, r.held_since, r.post_update_tokens


def test_same_seed_same_episode_other_seed_another(tmp_path):
    skills = {name: stats(10, 6, halted=1, ok_s=4.0, bad_s=9.0) for name in SKILLS}
    path = write(tmp_path / "c.json", skills)
    a = outcome(episode(path, 11))
    assert outcome(episode(path, 11)) == a
    assert any(outcome(episode(path, s)) != a for s in range(12, 16))


def test_empirical_draws_follow_the_measured_rate_and_durations():
    s = SkillStats(4, 1, 2, (10.0,), (1.0, 2.0, 3.0))
    rng = random.Random(0)
    draws = [s.draw(rng) for _ in range(4000)]
    ok = [d for d in draws if d.success]
    assert abs(len(ok) / len(draws) - 0.25) < 0.03
    assert {d.duration_s for d in ok} == {10.0}
    failed = [d for d in draws if not d.success]
    assert {d.duration_s for d in failed} == {1.0, 2.0, 3.0}
    assert abs(sum(d.halted for d in failed) / len(failed) - 2 / 3) < 0.04
    assert not any(d.halted for d in ok)


def test_skills_not_in_the_file_keep_the_builtin_values_and_are_listed(tmp_path):
    path = write(tmp_path / "c.json", {"handover": stats(2, 2)})
    r = episode(path, 0)
    assert "navigate" in r.uncalibrated_skills and "handover" not in r.uncalibrated_skills


@pytest.mark.parametrize(
    ("edit", "field"),
    [
        (lambda d: d.update(format="other"), "format"),
        (lambda d: d.update(version=2), "version"),
        (lambda d: d.update(skills={}), "skills"),
        (lambda d: d["skills"]["handover"].update(successes=5), "skills.handover.successes"),
        (lambda d: d["skills"]["handover"].update(trials=0), "skills.handover.trials"),
        (lambda d: d["skills"]["handover"].update(halted=3), "skills.handover.halted"),
        (lambda d: d["skills"]["handover"].update(success_s=[1.0]), "skills.handover.success_s"),
        (lambda d: d["skills"]["handover"]["failure_s"].__setitem__(0, -1.0), "skills.handover.failure_s[0]"),
        (lambda d: d["skills"]["handover"].update(failure_s="3 s"), "skills.handover.failure_s"),
    ],
)
def test_a_bad_file_is_one_line_naming_the_field(tmp_path, edit, field):
    doc = {"format": FORMAT, "version": VERSION, "skills": {"handover": stats(4, 2)}}
    edit(doc)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(CalibrationFileError) as err:
        SymbolicEpisodeConfig(calibration_path=path)
    message = str(err.value)
    assert err.value.field == field and repr(field) in message and str(path) in message
    assert "\n" not in message


def test_a_missing_or_non_json_file_is_one_line(tmp_path):
    with pytest.raises(CalibrationFileError, match="cannot be read"):
        load_skill_calibration(tmp_path / "nope.json")
    (tmp_path / "x.json").write_text("{not json")
    with pytest.raises(CalibrationFileError, match="is not JSON"):
        replace(SymbolicEpisodeConfig(), calibration_path=tmp_path / "x.json")


def test_without_a_file_the_builtin_model_is_used():
    cfg = SymbolicEpisodeConfig(procedure_id=PROCEDURE.procedure_id)
    assert cfg.calibration() is None
    r = run_episode(RoboAssistAgent(PROCEDURE), 0, cfg, WF)
    assert r.uncalibrated_skills == () and r.held_since is None
