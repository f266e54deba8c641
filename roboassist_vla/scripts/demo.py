"""`roboassist demo`, the main job at this stage of the project.

Builds the G1 with hands, renders every camera view to PNG, and writes a Rerun recording of a short
arm-raise-and-grasp motion (kinematic: joint positions are set, not controlled) with the four camera
streams and the joint states. It grows into the full deployment demo (policy stack in sim, Rerun
recording, report) as those parts land.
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
class RecordingConfig:
    enable: bool = True
    seconds: float = 3.0  # of motion
    fps: int = 10
    render: RenderConfig = field(default_factory=lambda: RenderConfig(width=320, height=240))


@dataclass
class DemoConfig:
    output_dir: Path = field(default_factory=lambda: outputs_root() / "demo")
    robot: G1Config = field(default_factory=lambda: G1Config(floating_base=False))
    render: RenderConfig = field(default_factory=RenderConfig)
    recording: RecordingConfig = field(default_factory=RecordingConfig)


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


def record_motion(model, names, cfg: DemoConfig) -> Path:
    """Arms from rest to ARMS_FORWARD, then the hands close; logged to ``<output_dir>/demo.rrd``."""
    import mujoco

    from roboassist_vla.sim.poses import ARMS_FORWARD, HANDS_CLOSED, apply_pose, blend_poses
    from roboassist_vla.sim.rendering import CameraRenderer
    from roboassist_vla.viz import RolloutLogger

    rec = cfg.recording
    path = cfg.output_dir / "demo.rrd"
    data = mujoco.MjData(model)
    frames = max(2, round(rec.seconds * rec.fps))
    joint_names = [model.joint(i).name for i in range(model.njnt)]
    grasp = {**ARMS_FORWARD, **HANDS_CLOSED}
    with (
        CameraRenderer(model, rec.render) as renderer,
        RolloutLogger(rrd_path=path, recording_id="demo", cameras=names.cameras) as log,
    ):
        for k in range(frames):
            phase = k / (frames - 1)
            # First half: raise the arms; second half: close the hands.
            if phase <= 0.5:
                pose = blend_poses({}, ARMS_FORWARD, phase / 0.5)
            else:
                pose = blend_poses(ARMS_FORWARD, grasp, (phase - 0.5) / 0.5)
            apply_pose(model, data, pose)
            log.set_time(k / rec.fps, k)
            log.log_images({camera: renderer.rgb(data, camera) for camera in names.cameras})
            log.log_joints(joint_names, data.qpos[model.jnt_qposadr])
    print(f"  rerun recording -> {path}  ({frames} frames x {len(names.cameras)} cameras, "
          f"{path.stat().st_size / 1e6:.1f} MB; view with `rerun {path}`)")  # fmt: skip
    return path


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
    if cfg.recording.enable:
        record_motion(model, names, cfg)
    return 0
