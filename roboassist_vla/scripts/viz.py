"""`roboassist viz <what>`: write a Rerun recording of recorded data (headless; open it with ``rerun FILE``).

    roboassist viz dataset --root=outputs/datasets --repo_id=roboassist/grasp_bottle --episode=0

``dataset``: one episode of a LeRobot dataset with its per-episode metadata (the same as
``roboassist dataset viz``; see :mod:`roboassist_vla.scripts.dataset`). The demo writes its own rollout
recording (``roboassist demo``).
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

import draccus

from roboassist_vla.scripts.dataset import VizConfig, run_viz

SUBCOMMANDS = ("dataset",)


def main(argv: Sequence[str] | None = None) -> int:
    args = list(argv or [])
    if not args or args[0] in ("-h", "--help", "help"):
        flags = " ".join(f"--{f}=..." for f in VizConfig.__dataclass_fields__)
        print(f"usage: roboassist viz dataset {flags}")
        return 0
    if args[0] != "dataset":
        print(f"roboassist viz: unknown subcommand {args[0]!r}; expected one of: {', '.join(SUBCOMMANDS)}",
              file=sys.stderr)  # fmt: skip
        return 2
    return run_viz(draccus.parse(VizConfig, args=args[1:], prog="roboassist viz dataset"))
