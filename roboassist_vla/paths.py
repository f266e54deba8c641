"""Where the project keeps what it builds or fetches outside git.

Everything large and regenerable (robot assets fetched at install time, decimated meshes,
datasets, checkpoints in training, rollouts) lives under one cache root, ``ROBOASSIST_HOME``
(default ``~/.cache/roboassist``), so that fresh clones (CI) reuse it and git never sees it.
"""

from __future__ import annotations

import os
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parent.parent


def cache_root() -> Path:
    """The cache root: ``$ROBOASSIST_HOME`` or ``~/.cache/roboassist``."""
    env = os.environ.get("ROBOASSIST_HOME")
    return Path(env).expanduser() if env else Path.home() / ".cache" / "roboassist"


def assets_root() -> Path:
    """Robot assets taken from packages at install time (see :mod:`roboassist_vla.sim.assets`)."""
    return cache_root() / "assets"


def outputs_root() -> Path:
    """Default folder for what the CLIs write (renders, reports, recordings): ``./outputs``."""
    return Path(os.environ.get("ROBOASSIST_OUTPUTS", "outputs"))
