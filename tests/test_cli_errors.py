"""Bad input at the command line: one line on stderr naming the flag or file, a non-zero exit, and
no work done first. In-process through the CLI's `main(argv)`; a subprocess where the exit path
itself is what is tested."""

import subprocess
import sys
import time
import types
from pathlib import Path

import pytest

from roboassist_vla import cli
from roboassist_vla.cli import COMMANDS
from roboassist_vla.cli import main as cli_main
from roboassist_vla.control.exceptions import UnreachableTarget
from roboassist_vla.data.exceptions import DatasetExistsError
from roboassist_vla.planner.exceptions import PlanValidationError
from roboassist_vla.safety.exceptions import InvalidSignalError
from roboassist_vla.sim.exceptions import ConfigError
from roboassist_vla.teleoperators.exceptions import TeleopConfigError


def _one_line(capsys, prefix: str) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert err[0].startswith(f"{prefix}: error: "), err
    return err[0]


@pytest.mark.parametrize(
    ("argv", "named"),
    [
        (["record", "--object=bottle", "--root=/proc/nope"], "root='/proc/nope': expected a writable folder"),
        (["record", "--object=bottle", "--root="], "root='': expected a path"),
        (["plan-bench", "--output_dir=/proc/nope"], "output_dir='/proc/nope'"),
        (["dataset", "summary", "--root="], "root='': expected a path"),
        (["dataset", "summary", "--root=/proc/nope"], "root='/proc/nope': expected an existing folder"),
        (["build-corpus", "--recipe=/no/such.yaml"], "recipe='/no/such.yaml': expected an existing file"),
        (["build-corpus", "--recipe=/bin/sh"], "recipe='/bin/sh': expected UTF-8 text"),
        (["views", "--output_dir=/proc/nope"], "output_dir='/proc/nope'"),
        (["train-monitor", "--output=/proc/nope/w.pt"], "output='/proc/nope'"),
    ],
)
def test_bad_path_is_one_line_before_any_work(argv, named, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    start = time.perf_counter()
    assert cli_main(argv) == 1
    words = [w for w in argv[:2] if not w.startswith("-")]
    assert named in _one_line(capsys, " ".join(["roboassist", *words]))
    assert time.perf_counter() - start < 20  # refused at start-up, not after a simulation
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("content", "named"),
    [
        (None, "no such file"),
        ("skill: [grasp\n", "not valid YAML at line 2"),
        ("- 1\n- 2\n", "expected a mapping of flags, got a YAML list"),
    ],
)
@pytest.mark.parametrize("verb", ["record", "plan-bench", "dataset summary"])
def test_missing_or_malformed_config_file(verb, content, named, tmp_path, capsys):
    path = tmp_path / "config.yaml"
    if content is not None:
        path.write_text(content)
    assert cli_main([*verb.split(), f"--config_path={path}"]) == 1
    line = _one_line(capsys, f"roboassist {verb}")
    assert f"config file {path}: {named}" in line


def test_unknown_flag_is_a_usage_error_without_usage_text(capsys):
    assert cli_main(["record", "--nope=1"]) == 2
    assert "unrecognized arguments: --nope=1" in _one_line(capsys, "roboassist record")


def test_value_the_parser_cannot_take_is_a_usage_error(capsys):
    # argparse reads "--" as the next option; draccus used to fail inside with an AttributeError.
    assert cli_main(["views", "--seed=--"]) == 2
    assert "--seed=--: a value cannot start with '--'" in _one_line(capsys, "roboassist views")


def test_dataset_without_subcommand_is_a_usage_error(capsys):
    assert cli_main(["dataset"]) == 2
    err = capsys.readouterr().err
    assert "usage: roboassist dataset <summary|verify|upgrade|viz>" in err
    assert cli_main(["dataset", "fly"]) == 2
    assert "unknown subcommand 'fly'" in _one_line(capsys, "roboassist dataset fly")
    assert cli_main(["dataset", "--help"]) == 0  # usage on request is not an error
    assert cli_main([]) == 2  # a missing verb: the list of verbs, on stderr


def test_the_prefix_names_the_command_as_typed(tmp_path, capsys):
    args = [f"--root={tmp_path}", "--repo_id=roboassist/none"]
    assert cli_main(["dataset", "viz", *args]) == 1
    via_dataset = _one_line(capsys, "roboassist dataset viz")
    assert cli_main(["viz", "dataset", *args]) == 1
    via_viz = _one_line(capsys, "roboassist viz dataset")
    assert via_dataset.split(": error: ")[1] == via_viz.split(": error: ")[1]
    assert "repo_id='roboassist/none'" in via_viz


def _family(name: str, module: str) -> type[Exception]:
    return type(name, (Exception,), {"__module__": module})


FAMILIES = {
    "sim": ConfigError("env.fps", 0, "a rate"),
    "data": DatasetExistsError(Path("/d")),
    "planner": PlanValidationError(2, "skill", "unknown"),
    "control": UnreachableTarget("right_palm", 0.2, 0.1, "0.01 m"),
    "safety": InvalidSignalError("clearance_m", "expected a float"),
    "teleop": TeleopConfigError("teleop.type", "x", "keyboard_ee"),
    # Families that other packages define (policies, eval): any class defined under roboassist_vla counts.
    "policy": type("PolicyError", (Exception,), {"__module__": "roboassist_vla.policies.exceptions"})(
        "bad ckpt"
    ),
    "eval": type("EvalError", (Exception,), {"__module__": "roboassist_vla.eval.exceptions"})("n < 1"),
}


@pytest.mark.parametrize("family", list(FAMILIES))
def test_every_error_family_is_one_line_exit_1(family, monkeypatch, capsys):
    error = FAMILIES[family]

    def main(argv):
        raise error

    module = types.ModuleType("raising_verb")
    module.main = main
    monkeypatch.setitem(sys.modules, "raising_verb", module)
    monkeypatch.setitem(COMMANDS, "raise", ("raising_verb", "raises a project error"))
    assert cli_main(["raise"]) == 1
    assert _one_line(capsys, "roboassist raise").endswith(cli.one_line(error))


def test_a_bug_is_not_hidden_as_one_line(monkeypatch):
    module = types.ModuleType("buggy_verb")
    module.main = lambda argv: 1 / 0
    monkeypatch.setitem(sys.modules, "buggy_verb", module)
    monkeypatch.setitem(COMMANDS, "bug", ("buggy_verb", "a bug"))
    with pytest.raises(ZeroDivisionError):
        cli_main(["bug"])


def test_exit_status_of_the_process(tmp_path):
    # The real exit path: the console script's sys.exit(main()).
    run = [sys.executable, "-m", "roboassist_vla.cli", "dataset"]
    result = subprocess.run(run, capture_output=True, text=True, timeout=120)
    assert result.returncode == 2 and "usage: roboassist dataset" in result.stderr
    run = [sys.executable, "-m", "roboassist_vla.cli", "record", "--object=bottle", "--root=/proc/nope"]
    result = subprocess.run(run, capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert result.returncode == 1 and len(result.stderr.strip().splitlines()) == 1, result.stderr
    assert "Traceback" not in result.stderr
