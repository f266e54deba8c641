"""Planner benchmark (``make bench-planner``): a thin wrapper of ``roboassist plan-bench``.

Run: ``.venv/bin/python bench/planner.py [--scenario=all] [--episodes=1000] [--workers=2]
[--anticipation_stages=1] [--planner_error.p_task=0.03] [--latency.prompt_cache=true] ...`` — the
same draccus flags as ``roboassist plan-bench`` (see :mod:`roboassist_vla.scripts.plan_bench`); the
report, plot and numbers are written under ``outputs/plan_bench/``. ``--anticipation_stages`` is
the anticipation horizon of every planning method (default ``null``: the whole procedure, as in
the paper).
"""

from __future__ import annotations

import sys

from roboassist_vla.scripts.plan_bench import main

if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
