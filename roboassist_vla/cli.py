"""`roboassist <verb> [--flag=value ...]`: one entry point, one module per verb (LeRobot style).

Verbs are imported lazily so that `roboassist info` does not pay for torch. A verb is one line in
``COMMANDS``: the command-line checks (:mod:`roboassist_vla.scripts.checks`) and the one-line errors
below apply to every verb alike.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from typing import NoReturn

from draccus.utils import DecodingError, DraccusException

from roboassist_vla.errors import UsageError, is_data_reader_error, is_project_error
from roboassist_vla.scripts.checks import check_command_line

HELP = ("-h", "--help", "help")
ERROR_EXIT, USAGE_EXIT, INTERRUPTED_EXIT = 1, 2, 130

COMMANDS: dict[str, tuple[str, str]] = {
    "demo": (
        "roboassist_vla.scripts.demo",
        "the main job: build the G1, render every camera, record a Rerun file",
    ),
    "deploy": (
        "roboassist_vla.scripts.deploy",
        "Algorithm 1 on the walking G1: planner, skills and safety run a procedure (rrd, log, report)",
    ),
    "info": ("roboassist_vla.scripts.info", "versions, render backend, model sizes"),
    "views": ("roboassist_vla.scripts.views", "pictures of a task's scene from every camera (PNG)"),
    "assets": ("roboassist_vla.scripts.fetch_assets", "fetch the G1 model and build decimated meshes"),
    "train-monitor": (
        "roboassist_vla.scripts.train_monitor",
        "record handover frames, train the learned L2 interaction monitor (CNN)",
    ),
    "plan-bench": (
        "roboassist_vla.scripts.plan_bench",
        "planner benchmark per scenario: RoboAssist vs FullReplan vs Reactive vs FSM (report + plot)",
    ),
    "record": (
        "roboassist_vla.scripts.record",
        "record demonstrations (scripted, teleop, augmented) into a LeRobot dataset",
    ),
    "build-corpus": (
        "roboassist_vla.scripts.build_corpus",
        "record every dataset of a recipe (datasets/*.yaml)",
    ),
    "dataset": (
        "roboassist_vla.scripts.dataset",
        "inspect datasets: summary, verify, upgrade, viz (Rerun .rrd)",
    ),
    "viz": ("roboassist_vla.scripts.viz", "Rerun recording of a dataset episode with its metadata"),
    "eval": (
        "roboassist_vla.scripts.eval",
        "the paper's experiment suites and the experts' (--suite=...|all): reports, figures, rows",
    ),
}


def usage() -> str:
    lines = ["usage: roboassist <command> [--flag=value ...]", "", "commands:"]
    lines += [f"  {name:14s} {help_}" for name, (_, help_) in COMMANDS.items()]
    lines += ["", "`roboassist <command> --help` lists a command's flags."]
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """Run one verb; its errors end as one line on stderr and a non-zero exit status.

    0: done; 1: a project error, a bad value, a file that cannot be read or written; 2: a command
    line that cannot run as written (no verb, unknown verb, subcommand or flag); 130: interrupted.
    """
    args = list(sys.argv[1:] if argv is None else argv)
    if args and args[0] in HELP:
        print(usage())
        return 0
    if not args:
        print(usage(), file=sys.stderr)  # a missing verb is a usage error: the list of verbs is the help
        return USAGE_EXIT
    command, rest = args[0], args[1:]
    if command not in COMMANDS:
        return fail(
            "roboassist", UsageError(f"unknown command {command!r}; expected one of: {', '.join(COMMANDS)}")
        )
    return run(command, rest)


def run(command: str, args: list[str]) -> int:
    """Check the command line, import the verb's module and call its ``main(args)``."""
    # The prefix names the command as typed, subcommand included: `roboassist dataset viz: error: ...`.
    words = [command, *args[:1]] if args and not args[0].startswith("-") else [command]
    prefix = " ".join(["roboassist", *words])
    try:
        with argparse_errors_raise():
            check_command_line(args)
            module = importlib.import_module(COMMANDS[command][0])
            return int(module.main(args) or 0)
    except KeyboardInterrupt:
        print(f"{prefix}: interrupted", file=sys.stderr)
        return INTERRUPTED_EXIT
    except Exception as err:  # only the user-facing kinds end here; the rest re-raise
        if not is_user_facing(err):
            raise
        return fail(prefix, err)


def is_user_facing(err: BaseException) -> bool:
    """Errors a user's input causes: the project's own families, flag parsing, files and folders.

    ``ROBOASSIST_TRACEBACK=1`` shows the traceback instead, for debugging."""
    if os.environ.get("ROBOASSIST_TRACEBACK") == "1":
        return False
    if is_project_error(err) or is_data_reader_error(err):
        return True
    return isinstance(err, (DraccusException, OSError, UsageError))


def fail(prefix: str, err: BaseException) -> int:
    print(f"{prefix}: error: {one_line(err)}", file=sys.stderr)
    return USAGE_EXIT if isinstance(err, UsageError) else ERROR_EXIT


def _raise_usage_error(parser: argparse.ArgumentParser, message: str) -> NoReturn:
    raise UsageError(message)


@contextmanager
def argparse_errors_raise() -> Iterator[None]:
    """``ArgumentParser.error`` raises :class:`UsageError` meanwhile: argparse's own prints the whole
    usage and exits, and a verb parsing with draccus cannot switch that off for every kind of error."""
    original = argparse.ArgumentParser.error
    argparse.ArgumentParser.error = _raise_usage_error  # type: ignore[method-assign]
    try:
        yield
    finally:
        argparse.ArgumentParser.error = original  # type: ignore[method-assign]


def one_line(err: BaseException) -> str:
    """The most specific line of an error: draccus wraps a config's own error in two more lines, or
    in a generic "Couldn't instantiate" whose cause is the config's error."""
    if isinstance(err, DraccusException) and not isinstance(err, DecodingError):
        while err.__cause__ is not None:
            err = err.__cause__
    text = str(err).strip()
    marker = "Underlying error is "
    if marker in text:
        text = text.split(marker, 1)[1].strip().strip('"')
    return text.splitlines()[0] if text else type(err).__name__


if __name__ == "__main__":
    sys.exit(main())
