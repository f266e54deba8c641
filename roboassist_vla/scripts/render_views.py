"""`roboassist demo` (for now): build the G1 with hands and render every camera view to PNG.

This is the most complete part of the pipeline that exists today; the main job grows into the
full deployment demo (policy stack in sim, Rerun recording, report) as those parts land.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import draccus
import numpy as np

from roboassist_vla.paths import outputs_root
from roboassist_vla.sim.rendering import RenderConfig
from roboassist_vla.sim.robot import G1Config


@dataclass
class RenderViewsConfig:
    output_dir: Path = field(default_factory=lambda: outputs_root() / "demo")
    robot: G1Config = field(default_factory=lambda: G1Config(floating_base=False))
    render: RenderConfig = field(default_factory=RenderConfig)


def contact_sheet(images: Sequence[np.ndarray], columns: int = 2) -> np.ndarray:
    """Tile equally sized RGB images row-major into one image (blank tiles pad the last row)."""
    rows = -(-len(images) // columns)
    blank = np.zeros_like(images[0])
    tiles = list(images) + [blank] * (rows * columns - len(images))
    return np.vstack([np.hstack(tiles[r * columns : (r + 1) * columns]) for r in range(rows)])


def main(argv: Sequence[str] | None = None) -> int:
    cfg = draccus.parse(RenderViewsConfig, args=argv, prog="roboassist demo")
    import cv2
    import mujoco

    from roboassist_vla.sim import GL_BACKEND
    from roboassist_vla.sim.model_info import ModelSummary
    from roboassist_vla.sim.poses import ARMS_FORWARD, apply_pose
    from roboassist_vla.sim.rendering import CameraRenderer
    from roboassist_vla.sim.stage import StageConfig, build_stage

    t0 = time.perf_counter()
    model, names = build_stage(StageConfig(robot=cfg.robot))
    build_s = time.perf_counter() - t0
    data = mujoco.MjData(model)
    apply_pose(model, data, ARMS_FORWARD)
    print(f"built G1 + {cfg.robot.hand} hands ({cfg.robot.mesh_quality} meshes) in {build_s:.2f} s")
    print(f"  {ModelSummary.of(model).line()}")
    print(f"  render backend MUJOCO_GL={GL_BACKEND}, {cfg.render.width}x{cfg.render.height}")

    cfg.output_dir.mkdir(parents=True, exist_ok=True)
    images = []
    with CameraRenderer(model, cfg.render) as renderer:
        for camera in names.cameras:
            renderer.rgb(data, camera)  # first frame pays for uploads; time the second
            t = time.perf_counter()
            rgb = renderer.rgb(data, camera)
            ms = (time.perf_counter() - t) * 1e3
            path = cfg.output_dir / f"{camera}.png"
            cv2.imwrite(str(path), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
            images.append(rgb)
            print(f"  camera {camera:12s} -> {path}  ({ms:.1f} ms/frame)")
    sheet = cfg.output_dir / "views.png"
    cv2.imwrite(str(sheet), cv2.cvtColor(contact_sheet(images), cv2.COLOR_RGB2BGR))
    print(f"  all views      -> {sheet}")
    return 0
