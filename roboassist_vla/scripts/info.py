"""`roboassist info`: versions, render backend and the robot model's sizes."""

from __future__ import annotations

import platform
from collections.abc import Sequence
from dataclasses import dataclass
from importlib import metadata

from roboassist_vla.scripts.checks import parse_config
from roboassist_vla.sim.assets import g1_dir

PACKAGES = (
    "roboassist_vla", "lerobot", "torch", "mujoco", "mink", "onnxruntime", "opencv-python-headless",
    "datasets", "huggingface-hub", "rerun-sdk", "gymnasium", "draccus",
)  # fmt: skip


@dataclass
class InfoConfig:
    hand: str = "inspire"


def package_versions() -> dict[str, str]:
    versions = {}
    for name in PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = "not installed"
    return versions


def main(argv: Sequence[str] | None = None) -> int:
    cfg = parse_config(InfoConfig, argv, prog="roboassist info")
    from roboassist_vla.sim import GL_BACKEND
    from roboassist_vla.sim.model_info import ModelSummary
    from roboassist_vla.sim.robot import G1Config
    from roboassist_vla.sim.stage import StageConfig, build_stage

    G1Config(hand=cfg.hand)  # a bad hand fails here, before anything is printed
    print(f"python {platform.python_version()} ({platform.machine()})")
    for name, version in package_versions().items():
        print(f"{name:24s} {version}")
    print(f"render backend           MUJOCO_GL={GL_BACKEND}")
    print(f"G1 assets                {g1_dir()}")
    for quality in ("decimated", "original"):
        model, names = build_stage(StageConfig(robot=G1Config(hand=cfg.hand, mesh_quality=quality)))
        print(f"G1 + {cfg.hand} hands ({quality} meshes): {ModelSummary.of(model).line()}")
    print(f"actuators                {len(names.body_actuators)} body + {len(names.hand_actuators)} hand")
    print(f"cameras                  {', '.join(names.cameras)}")
    return 0
