"""A bare stage for the robot: floor, two fill lights and the global camera.

This is the smallest world the G1 compiles in (it needs a ``floor`` geom); the operating-room
scene builds on the same pieces. The global camera stands in for the paper's ZED 2i.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

from roboassist_vla.sim.cameras import GLOBAL_CAMERA, CameraPlacement, add_camera
from roboassist_vla.sim.physics import set_physics_options
from roboassist_vla.sim.robot import G1Config, G1Model, compile_spec, load_g1_spec


def look_at(
    pos: tuple[float, float, float], target: tuple[float, float, float], fovy: float = 60.0
) -> CameraPlacement:
    """A world-fixed camera at ``pos`` (m) looking at ``target`` (m), image up toward +z."""
    look = np.subtract(target, pos)
    return CameraPlacement("world", pos, tuple(look.tolist()), up=(0.0, 0.0, 1.0), fovy=fovy)


@dataclass
class StageConfig:
    """Robot on a floor under two fill lights, seen by the global camera; physics step in s."""

    robot: G1Config = field(default_factory=G1Config)
    timestep: float = 0.002
    global_camera: CameraPlacement = field(
        default_factory=lambda: look_at((1.6, -1.2, 1.45), (0.0, 0.0, 0.8), fovy=55.0)
    )


def add_fill_lights(spec: mujoco.MjSpec) -> None:
    """Two soft directional fill lights (the paper's LED panels) and no headlight.

    Lighting is computed per vertex on the CPU rasterizer, so each light costs ~1 ms per frame of
    the robot; the camera-attached headlight adds nothing the fill lights' ambient term does not.
    """
    spec.visual.headlight.active = 0
    for name, pos, direction in (
        ("fill_light_left", (2.0, 2.0, 3.0), (-0.5, -0.6, -1.0)),
        ("fill_light_right", (-1.0, -2.0, 3.0), (0.4, 0.6, -1.0)),
    ):
        spec.worldbody.add_light(
            name=name, pos=list(pos), dir=list(direction), diffuse=[0.55, 0.55, 0.55],
            ambient=[0.22, 0.22, 0.22], specular=[0.1, 0.1, 0.1],
            type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL, castshadow=False,
        )  # fmt: skip


def add_backdrop(spec: mujoco.MjSpec) -> None:
    """A neutral gradient sky so the world past the floor is not black (drawn once per frame)."""
    spec.add_texture(
        name="backdrop",
        type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
        rgb1=[0.85, 0.88, 0.9],
        rgb2=[0.45, 0.5, 0.55],
        width=64,
        height=384,
    )


def build_stage(cfg: StageConfig | None = None) -> tuple[mujoco.MjModel, G1Model]:
    """Compile the stage; returns the model and the names of the robot's parts."""
    cfg = cfg or StageConfig()
    spec, names = load_g1_spec(cfg.robot)
    set_physics_options(spec, cfg.timestep)
    add_fill_lights(spec)
    add_backdrop(spec)
    add_camera(spec, GLOBAL_CAMERA, cfg.global_camera)
    model = compile_spec(spec)
    return model, G1Model(**{**names.__dict__, "cameras": (GLOBAL_CAMERA, *names.cameras)})
