"""`roboassist record`: record demonstrations of one skill into a LeRobot v3 dataset.

    roboassist record --skill=grasp --object=syringe --episodes=50 --seed=0 --root=outputs/datasets

writes ``outputs/datasets/roboassist/grasp_syringe`` (videos of ``--cameras``, ``observation.state``,
``action``, a task string per episode, metadata in ``meta/roboassist_episodes.jsonl``). Only
successful episodes are kept unless ``--keep_failures=true``. Every saved episode is durable at once:
Ctrl-C or a kill keeps them, and the same command with ``--resume=true`` records the rest.

    roboassist record --skill=place --source=augmented --augment.source_root=outputs/datasets \\
        --augment.per_source=10 --seed=1000 --root=outputs/augmented

generates 10 episodes per successful source episode, MimicGen-style (the source re-targeted to each new
seed's object frame, replayed in the sim, successes kept), into ``outputs/augmented/roboassist/place``
with ``source="augmented"`` and the source episode's index and seed in the metadata.

    roboassist record --skill=grasp --object=bottle --source=teleop --teleop.type=keyboard_ee --episodes=5

lets a person drive each episode (keyboard through pynput, or ``--teleop.type=gamepad_ee``; the MuJoCo
viewer opens when a display exists): an episode ends at the task's success or on enter (save),
backspace discards it and records the same scene again, esc stops (everything saved stays).
Headless, a key script drives it: ``--teleop.key_script="i:26,d:25,g:41,w:18,a:30,c:12,t:30"``.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

from roboassist_vla.data.collection import RecordConfig, RecordingSummary, record
from roboassist_vla.scripts.checks import output_dir, parse_config

INTERRUPTED_EXIT = 130


def report(command: str, summary: RecordingSummary) -> int:
    """Print the run's summary line (or the interruption line); the exit status."""
    if summary.interrupted:
        print(
            f"roboassist {command}: interrupted; {summary.saved} episodes saved in {summary.root} "
            "(run again with --resume=true to continue)",
            file=sys.stderr,
        )
        return INTERRUPTED_EXIT
    print(summary.line())
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    cfg = parse_config(RecordConfig, argv, prog="roboassist record")
    output_dir("root", cfg.root)  # before any simulation: a bad root would fail at the first save
    return report("record", record(cfg))
