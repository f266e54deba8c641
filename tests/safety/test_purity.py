"""The safety core stays pure: importing it pulls in neither MuJoCo nor torch."""

from __future__ import annotations

import subprocess
import sys


def test_no_mujoco_or_torch_import() -> None:
    code = (
        "import sys, roboassist_vla.safety, roboassist_vla.safety.monitors;"
        "import roboassist_vla.safety.fault_injection;"
        "bad = sorted(m for m in sys.modules if m.split('.')[0] in ('mujoco', 'torch', 'mink'));"
        "print(bad); sys.exit(1 if bad else 0)"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stdout + result.stderr
