"""`roboassist demo`, the main job at this stage of the project.

1. Builds the G1 with Inspire hands on the bare stage and renders every camera to PNG.
2. Runs the approach episode in the operating room (:mod:`roboassist_vla.runtime.approach_episode`):
   the RL locomotion policy walks the G1 from the sterile table to the handover table, then toward
   the surgeon with a goal inside Ω_op, every command through the safety arbiter (the L3 runtime
   supervisor and L1 navigation regulation); the cameras, joints, base path, L1's clearance, α and
   speeds and L3's latch go to a Rerun recording, the numbers to a short report.
3. Runs the handover episode (:mod:`roboassist_vla.runtime.handover_episode`): the scripted handover
   expert at the handover table through L3 + L2 (the learned monitor on rendered frames, the geometric
   monitor logged as ground truth); the surgeon's hand flinches once, L2 interrupts, backs off and
   resumes. Logged to the same recording under ``handover/`` on its own timelines, and a report section.

It grows into the full deployment demo (planner, experts, all safety layers) as those parts land.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import draccus
import numpy as np

from roboassist_vla.paths import outputs_root
from roboassist_vla.runtime.approach_episode import ApproachEpisodeConfig
from roboassist_vla.runtime.handover_episode import HandoverEpisodeConfig
from roboassist_vla.sim.rendering import RenderConfig
from roboassist_vla.sim.robot import G1Config


@dataclass
class DemoConfig:
    """``robot``/``render``: the stage views; ``episode``: the approach episode and ``handover``
    the supervised handover episode (``run_episode=false`` / ``run_handover=false`` skip them)."""

    output_dir: Path = field(default_factory=lambda: outputs_root() / "demo")
    robot: G1Config = field(default_factory=lambda: G1Config(floating_base=False))
    render: RenderConfig = field(default_factory=RenderConfig)
    episode: ApproachEpisodeConfig = field(default_factory=ApproachEpisodeConfig)
    handover: HandoverEpisodeConfig = field(default_factory=HandoverEpisodeConfig)
    # Last on purpose: draccus 0.11 fails reading the docstring of a nested config that ends a class.
    run_episode: bool = True
    run_handover: bool = True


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
    if cfg.run_episode or cfg.run_handover:
        run_episode(cfg)
    return 0


def run_episode(cfg: DemoConfig) -> None:
    """The approach and handover episodes, recorded to ``demo.rrd`` and summarised in ``report.md``."""
    from roboassist_vla.runtime.approach_episode import report_markdown, run_approach_episode
    from roboassist_vla.runtime.handover_episode import report_section, run_handover_episode
    from roboassist_vla.viz import RolloutLogger

    episode = cfg.episode
    rrd = cfg.output_dir / "demo.rrd"
    text = "# RoboAssist demo\n"
    with RolloutLogger(rrd_path=rrd, recording_id=f"demo-seed{episode.seed}", cameras=episode.cameras) as log:
        if cfg.run_episode:
            print(f"approach episode (seed {episode.seed}): sterile -> handover table -> toward the surgeon")
            report = run_approach_episode(episode, log)
            text = report_markdown(report, episode, {"rerun recording": f"`{rrd}` (view with `rerun {rrd}`)"})
            print(text)
        if cfg.run_handover:
            handover = cfg.handover
            print(f"handover episode (seed {handover.seed}): L3 + L2 (learned), the surgeon's hand flinches")
            section = report_section(run_handover_episode(handover, log), handover)
            text += section
            print(section)
    (cfg.output_dir / "report.md").write_text(text)
    print(f"  rerun recording -> {rrd}  ({rrd.stat().st_size / 1e6:.1f} MB)")
    print(f"  report          -> {cfg.output_dir / 'report.md'}")
