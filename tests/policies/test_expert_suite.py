"""`roboassist eval --suite=experts`: rows, success by the env's own predicate, report and plot."""

from __future__ import annotations

import json

import pytest

from roboassist_vla.data.collection import RecordConfig, expert_class, make_env
from roboassist_vla.data.experts.rollout import run_expert_episode
from roboassist_vla.eval.errors import EvalConfigError
from roboassist_vla.eval.expert_suite import ExpertSuiteConfig, run_suite, write_report
from roboassist_vla.policies.errors import PolicyConfigError
from roboassist_vla.scripts.eval import main as eval_main


def test_suite_counts_success_with_the_envs_predicate_and_writes_report_and_plot(tiny_run, tmp_path):
    cfg = ExpertSuiteConfig(
        experts=["grasp_bottle"],
        checkpoints=tiny_run.output_dir / "experts",
        episodes=1,
        seed0=0,
        max_steps=160,
        output_dir=tmp_path,
        progress=False,
    )
    rows = run_suite(cfg)
    by_method = {r["method"]: r for r in rows}
    assert set(by_method) == {"roboassist_expert", "scripted"}
    # The scripted row is the same episode as a direct rollout, judged by the same env predicate.
    env = make_env(RecordConfig(skill="grasp", object="bottle"))
    try:
        direct = run_expert_episode(env, expert_class("grasp")(env), 0, 160)
    finally:
        env.close()
    assert by_method["scripted"]["success"] is direct.success is True
    assert by_method["scripted"]["steps"] == direct.steps
    # A 6-step policy cannot grasp: the predicate says so, it is not assumed.
    assert (
        by_method["roboassist_expert"]["success"] is False and by_method["roboassist_expert"]["steps"] == 160
    )
    report = write_report(cfg, rows)
    assert "| grasp_bottle | 0/1 = 0%" in report and "1/1 = 100%" in report
    assert (tmp_path / "success.png").stat().st_size > 1000
    # Resumable: a second run reuses the rows instead of re-running them.
    assert len(run_suite(cfg)) == 2
    assert len((tmp_path / "episodes.jsonl").read_text().splitlines()) == 2


def test_bad_suite_and_expert_are_one_line_errors():
    with pytest.raises(EvalConfigError, match="suite='nope'"):
        eval_main(["--suite=nope"])
    with pytest.raises(PolicyConfigError, match="experts='grasp_teapot'"):
        ExpertSuiteConfig(experts=["grasp_teapot"])


def test_card_records_the_command_and_lineage(tiny_run):
    card = json.loads((tiny_run.output_dir / "experts" / "grasp_bottle" / "card.json").read_text())
    for key in ("command", "git_revision", "stage1_sha256", "episodes_train", "seed_range", "stage2_cpu_s"):
        assert card[key] not in (None, "")
    assert (
        (tiny_run.output_dir / "experts" / "grasp_bottle" / "README.md")
        .read_text()
        .startswith("# RoboAssist")
    )
