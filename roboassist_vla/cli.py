"""`roboassist <verb> [--flag=value ...]`: one entry point, one module per verb (LeRobot style).

Verbs are imported lazily so that `roboassist info` does not pay for torch.
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Sequence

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
    "dataset": ("roboassist_vla.scripts.dataset", "inspect datasets: summary, viz (Rerun .rrd)"),
    "viz": ("roboassist_vla.scripts.viz", "Rerun recording of a dataset episode with its metadata"),
}


def usage() -> str:
    lines = ["usage: roboassist <command> [--flag=value ...]", "", "commands:"]
    lines += [f"  {name:14s} {help_}" for name, (_, help_) in COMMANDS.items()]
    lines += ["", "`roboassist <command> --help` lists a command's flags."]
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    if not args or args[0] in ("-h", "--help", "help"):
        print(usage())
        return 0
    command, rest = args[0], args[1:]
    if command not in COMMANDS:
        print(
            f"roboassist: unknown command {command!r}; expected one of: {', '.join(COMMANDS)}",
            file=sys.stderr,
        )
        return 2
    module = importlib.import_module(COMMANDS[command][0])
    from draccus.utils import DecodingError

    from roboassist_vla.data.exceptions import DataError
    from roboassist_vla.sim.exceptions import SimError

    try:
        return int(module.main(rest) or 0)
    except (SimError, DataError, DecodingError) as err:
        print(f"roboassist {command}: error: {one_line(err)}", file=sys.stderr)
        return 1


def one_line(err: Exception) -> str:
    """The most specific line of an error: draccus wraps a config's own error in two more lines."""
    text = str(err).strip()
    marker = "Underlying error is "
    if marker in text:
        text = text.split(marker, 1)[1].strip().strip('"')
    return text.splitlines()[0] if text else type(err).__name__


if __name__ == "__main__":
    sys.exit(main())
