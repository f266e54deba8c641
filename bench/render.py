"""Rendering and physics benchmark of the G1 + hands on the bare stage (`make bench-render`).

Prints ms per frame for every camera at each resolution, with the decimated visual meshes (the
default) and the original STLs measured in the same run, their ratio, and physics steps per second.
Targets (issue 2): <= 20 ms per 640x480 frame and <= 10 ms at training resolution, decimated.
Machines are noisy: compare the ratios of one run, not absolute numbers across runs.
"""

from __future__ import annotations

import json
import statistics
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import draccus

import roboassist_vla.sim  # noqa: F401  (chooses MUJOCO_GL first)


@dataclass
class RenderBenchConfig:
    frames: int = 30  # timed frames per camera and resolution (after 3 warm-up frames)
    resolutions: list[str] = field(default_factory=lambda: ["640x480", "224x224", "96x96"])
    physics_steps: int = 5000  # 10 s of simulated time at 2 ms
    output: Path = Path("outputs/bench/render.json")


def time_cameras(quality: str, width: int, height: int, frames: int) -> dict[str, float]:
    """Median ms per frame of each camera, robot in the arms-forward pose."""
    import mujoco

    from roboassist_vla.sim.poses import ARMS_FORWARD, apply_pose
    from roboassist_vla.sim.rendering import CameraRenderer, RenderConfig
    from roboassist_vla.sim.robot import G1Config
    from roboassist_vla.sim.stage import StageConfig, build_stage

    model, names = build_stage(StageConfig(robot=G1Config(floating_base=False, mesh_quality=quality)))
    data = mujoco.MjData(model)
    apply_pose(model, data, ARMS_FORWARD)
    out = {}
    with CameraRenderer(model, RenderConfig(width=width, height=height)) as renderer:
        for camera in names.cameras:
            for _ in range(3):
                renderer.rgb(data, camera)
            samples = []
            for _ in range(frames):
                t = time.perf_counter()
                renderer.rgb(data, camera)
                samples.append((time.perf_counter() - t) * 1e3)
            out[camera] = statistics.median(samples)
    return out


def physics_steps_per_second(floating_base: bool, steps: int) -> float:
    import mujoco

    from roboassist_vla.sim.robot import G1Config
    from roboassist_vla.sim.stage import StageConfig, build_stage

    model, _ = build_stage(StageConfig(robot=G1Config(floating_base=floating_base)))
    data = mujoco.MjData(model)
    t = time.perf_counter()
    for _ in range(steps):
        mujoco.mj_step(model, data)
    return steps / (time.perf_counter() - t)


def main() -> None:
    cfg = draccus.parse(RenderBenchConfig)
    from roboassist_vla.sim import GL_BACKEND
    from roboassist_vla.sim.model_info import ModelSummary
    from roboassist_vla.sim.robot import G1Config
    from roboassist_vla.sim.stage import StageConfig, build_stage

    triangles = {
        q: ModelSummary.of(build_stage(StageConfig(robot=G1Config(mesh_quality=q)))[0]).triangles
        for q in ("decimated", "original")
    }
    print(f"MUJOCO_GL={GL_BACKEND}; visual mesh triangles: decimated {triangles['decimated']}, "
          f"original {triangles['original']}")  # fmt: skip
    results: dict = {"backend": GL_BACKEND, "triangles": triangles, "ms_per_frame": {}}
    print(f"{'resolution':>10s} {'camera':>12s} {'decimated ms':>13s} {'original ms':>12s} {'ratio':>6s}")
    for res in cfg.resolutions:
        width, height = (int(v) for v in res.split("x"))
        dec = time_cameras("decimated", width, height, cfg.frames)
        orig = time_cameras("original", width, height, cfg.frames)
        results["ms_per_frame"][res] = {"decimated": dec, "original": orig}
        for camera in dec:
            ratio = orig[camera] / dec[camera]
            print(f"{res:>10s} {camera:>12s} {dec[camera]:13.2f} {orig[camera]:12.2f} {ratio:6.2f}x")
    free = physics_steps_per_second(True, cfg.physics_steps)
    fixed = physics_steps_per_second(False, cfg.physics_steps)
    results["physics_steps_per_s"] = {"floating_base": free, "fixed_base": fixed}
    print(f"physics: {free:,.0f} steps/s floating base ({free * 0.002:.1f}x real time at 2 ms), "
          f"{fixed:,.0f} steps/s fixed base")  # fmt: skip
    cfg.output.parent.mkdir(parents=True, exist_ok=True)
    cfg.output.write_text(
        json.dumps({"config": {k: str(v) for k, v in asdict(cfg).items()}, **results}, indent=1)
    )
    print(f"wrote {cfg.output}")


if __name__ == "__main__":
    main()
