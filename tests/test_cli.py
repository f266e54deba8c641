"""The `roboassist` CLI as a user runs it: a subprocess, real files."""

import os
import subprocess
import sys

import cv2

from roboassist_vla.viz.rrd_summary import logged_rows


def _run(*args: str, cwd=None) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "roboassist_vla.cli", *args],
        capture_output=True, text=True, timeout=300, cwd=cwd, env={**os.environ},
    )  # fmt: skip


def test_demo_renders_every_camera_and_runs_the_deployment(tmp_path):
    out = tmp_path / "views"
    result = _run(
        "demo", f"--output_dir={out}", "--render.width=96", "--render.height=72",
        "--deploy.base=kinematic", "--deploy.max_sim_s=1.5", "--deploy.rerun.every_s=0.5",
        "--deploy.rerun.width=64", "--deploy.rerun.height=48",
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    for camera in ("global", "head", "left_wrist", "right_wrist"):
        image = cv2.imread(str(out / f"{camera}.png"))
        assert image is not None and image.shape == (72, 96, 3), camera
        assert image.std() > 3.0
    assert cv2.imread(str(out / "views.png")).shape == (144, 192, 3)
    assert "MUJOCO_GL=" in result.stdout and "nu=41" in result.stdout
    # 1.5 s of deployment, one frame every 0.5 s of simulated time.
    rows = logged_rows(out / "deploy" / "deploy.rrd")
    frames = rows["/cameras/global"]
    assert 3 <= frames <= 4
    for stream in ("/cameras/head", "/cameras/right_wrist", "/robot/joints/right_elbow_joint/q",
                   "/safety/l1/clearance_m", "/safety/l1/alpha", "/robot/base"):  # fmt: skip
        assert rows[stream] == frames, stream
    assert rows["/skills/timeline"] + rows["/skills/running"] >= 1
    report = (out / "deploy" / "report.md").read_text()
    assert "## Outcome: FAILURE" in report and "stopped at max_sim_s=1.5" in report and "## Missing" in report
    assert (out / "deploy" / "agent_log.jsonl").read_text().count("\n") >= 5
    assert "outcome: FAILURE" in result.stdout


def test_info_prints_versions_and_model_sizes():
    result = _run("info")
    assert result.returncode == 0, result.stderr
    assert "mujoco" in result.stdout and "3.11.0" in result.stdout
    assert "nq=58 nv=57 nu=41" in result.stdout
    assert "triangles=" in result.stdout


def test_bad_flag_value_is_a_one_line_error(tmp_path):
    result = _run("demo", f"--output_dir={tmp_path}", "--robot.hand=hook")
    assert result.returncode == 1
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "robot.hand" in lines[0], result.stderr


def test_unknown_command_is_refused():
    result = _run("fly")
    assert result.returncode == 2 and "unknown command 'fly'" in result.stderr


def test_every_command_prints_its_flags():
    from roboassist_vla.cli import COMMANDS

    for command in COMMANDS:
        result = _run(command, "--help")
        assert result.returncode == 0, (command, result.stderr[-500:])
        assert "--" in result.stdout, command
