"""`roboassist demo`, the main job: the deployment of the policy stack on the paper's example.

1. Builds the G1 with Inspire hands on the bare stage and renders every camera to PNG.
2. Runs ``roboassist deploy`` (:mod:`roboassist_vla.scripts.deploy`) on the paper's example
   procedure: minor excision, where the surgeon's disinfection gates the surgical instrument and the
   gauze; one request-order update swaps them; the walking G1 fetches each from the sterile table
   and hands it over under L3 and L1, with the RoboAssist agent deciding. Prints the outcome by the
   paper's success definition and writes ``deploy.rrd``, ``agent_log.jsonl`` and ``report.md``.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

import draccus
import numpy as np

from roboassist_vla.paths import outputs_root
from roboassist_vla.runtime.deployment_config import DeploymentConfig
from roboassist_vla.sim.rendering import RenderConfig
from roboassist_vla.sim.robot import G1Config


@dataclass
class DemoConfig:
    """``robot``/``render``: the stage views; ``deploy``: the deployment (``run_deploy=false`` skips it)."""

    output_dir: Path = field(default_factory=lambda: outputs_root() / "demo")
    robot: G1Config = field(default_factory=lambda: G1Config(floating_base=False))
    render: RenderConfig = field(default_factory=RenderConfig)
    # The deployment's defaults are the paper's example (see DeploymentConfig).
    deploy: DeploymentConfig = field(default_factory=DeploymentConfig)
    # Last on purpose: draccus 0.11 fails reading the docstring of a nested config that ends a class.
    run_deploy: bool = True


def contact_sheet(images: Sequence[np.ndarray], columns: int = 2) -> np.ndarray:
    """Tile equally sized RGB images row-major into one image (blank tiles pad the last row)."""
    rows = -(-len(images) // columns)
    blank = np.zeros_like(images[0])
    tiles = list(images) + [blank] * (rows * columns - len(images))
    return np.vstack([np.hstack(tiles[r * columns : (r + 1) * columns]) for r in range(rows)])


def render_views(model, names, data, cfg: DemoConfig) -> None:
    """Every camera at ``cfg.render`` size to ``<output_dir>/<camera>.png`` plus ``views.png``."""
    import cv2

    from roboassist_vla.sim.rendering import CameraRenderer

    images = []
    with CameraRenderer(model, cfg.render) as renderer:
        for camera in names.cameras:
            renderer.rgb(data, camera)  # the first frame pays for uploads; time the second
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


def main(argv: Sequence[str] | None = None) -> int:
    cfg = draccus.parse(DemoConfig, args=argv, prog="roboassist demo")
    import mujoco

    from roboassist_vla.sim import GL_BACKEND
    from roboassist_vla.sim.model_info import ModelSummary
    from roboassist_vla.sim.poses import ARMS_FORWARD, apply_pose
    from roboassist_vla.sim.stage import StageConfig, build_stage

    t0 = time.perf_counter()
    model, names = build_stage(StageConfig(robot=cfg.robot))
    print(
        f"built G1 + {cfg.robot.hand} hands ({cfg.robot.mesh_quality} meshes) "
        f"in {time.perf_counter() - t0:.2f} s"
    )
    print(f"  {ModelSummary.of(model).line()}")
    print(f"  render backend MUJOCO_GL={GL_BACKEND}, {cfg.render.width}x{cfg.render.height}")
    cfg.output_dir.mkdir(parents=True, exist_ok=True)
    data = mujoco.MjData(model)
    apply_pose(model, data, ARMS_FORWARD)
    render_views(model, names, data, cfg)
    if cfg.run_deploy:
        run_deployment(cfg)
    return 0


def run_deployment(cfg: DemoConfig) -> None:
    """The deployment of ``cfg.deploy`` into ``<output_dir>/deploy``, printed."""
    from roboassist_vla.runtime.deploy_report import report_markdown
    from roboassist_vla.scripts.deploy import run

    d = replace(cfg.deploy, output_dir=cfg.output_dir, run_name=cfg.deploy.run_name or "deploy")
    print(f"deployment: {d.procedure} {list(d.objects)}, seed {d.seed}, {d.method}, {d.base} base")
    t = time.perf_counter()
    result = run(d)
    print(report_markdown(result))
    out = d.output_dir / d.name
    print(f"outcome: {'SUCCESS' if result.success else 'FAILURE: ' + result.failure} "
          f"({time.perf_counter() - t:.0f} s wall)")  # fmt: skip
    print(f"  rerun recording -> {out / 'deploy.rrd'}\n  agent log       -> {out / 'agent_log.jsonl'}")
    print(f"  report          -> {out / 'report.md'}")
