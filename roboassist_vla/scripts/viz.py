"""`roboassist viz <what>`: write a Rerun recording of recorded data (headless; open it with ``rerun FILE``).

    roboassist viz dataset --root=outputs/datasets --repo_id=roboassist/grasp_bottle --episode=0

``dataset``: one episode of a LeRobot dataset with its per-episode metadata (the same as
``roboassist dataset viz``; see :mod:`roboassist_vla.scripts.dataset`). The demo writes its own rollout
recording (``roboassist demo``).
"""

from __future__ import annotations

from collections.abc import Sequence

from roboassist_vla.scripts.dataset import VizConfig, run_subcommand, run_viz

SUBCOMMANDS = {"dataset": (VizConfig, run_viz)}


def main(argv: Sequence[str] | None = None) -> int:
    return run_subcommand("viz", SUBCOMMANDS, argv)
