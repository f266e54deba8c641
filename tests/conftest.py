"""Shared test setup: no hub downloads; MuJoCo's GL backend is chosen before any test imports mujoco."""

import os

os.environ.setdefault("HF_HUB_OFFLINE", "1")

import roboassist_vla.sim  # noqa: F401  (sets MUJOCO_GL to EGL or OSMesa before `import mujoco`)
