"""Camera placements: the robot's head and wrist cameras and the global (ZED 2i) camera.

MuJoCo cameras look along their frame's -z axis with +y up in the image; a placement is given
here as a position and a viewing direction in the parent body's frame, which is easier to read
and check than a quaternion. All cameras of the paper stream 640x480 @ 30 fps; the rendered
resolution is chosen at render time (:class:`roboassist_vla.sim.rendering.RenderConfig`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

from roboassist_vla.sim.exceptions import ConfigError

# The fixed names every layer uses (LeRobot image keys are ``observation.images.<name>``).
HEAD_CAMERA = "head"
LEFT_WRIST_CAMERA = "left_wrist"
RIGHT_WRIST_CAMERA = "right_wrist"
GLOBAL_CAMERA = "global"


def camera_for_key(key: str, primary_side: str) -> str:
    """The model camera behind an observation key: ``wrist`` is the primary arm's wrist camera
    (``<side>_wrist``); ``global``, ``head`` and explicit names map to themselves."""
    if key == "wrist":
        return f"{primary_side}_wrist"
    return {"global": GLOBAL_CAMERA, "head": HEAD_CAMERA}.get(key, key)


@dataclass
class CameraPlacement:
    """A camera rigidly attached to a body.

    Attributes:
        body: parent body name (``"world"`` for a fixed camera).
        pos: position in the parent frame, m.
        look: viewing direction in the parent frame (normalised here).
        up: approximate image-up direction in the parent frame; made orthogonal to ``look``.
        fovy: vertical field of view, degrees.
    """

    body: str
    pos: tuple[float, float, float]
    look: tuple[float, float, float]
    up: tuple[float, float, float] = (0.0, 0.0, 1.0)
    fovy: float = 58.0

    def xyaxes(self) -> list[float]:
        """MuJoCo ``xyaxes``: image right (x) and image up (y) axes in the parent frame."""
        look = np.asarray(self.look, float)
        norm = np.linalg.norm(look)
        if norm < 1e-6:
            raise ConfigError("camera.look", self.look, "a non-zero direction")
        look /= norm
        up = np.asarray(self.up, float)
        up = up - look * float(up @ look)
        if np.linalg.norm(up) < 1e-6:
            raise ConfigError("camera.up", self.up, "a direction not parallel to camera.look")
        up /= np.linalg.norm(up)
        right = np.cross(look, up)
        return [*right.tolist(), *up.tolist()]


def _pitched(pitch_deg: float) -> tuple[float, float, float]:
    """Forward (+x) direction pitched down by ``pitch_deg``."""
    a = np.deg2rad(pitch_deg)
    return (float(np.cos(a)), 0.0, float(-np.sin(a)))


@dataclass
class RobotCameras:
    """The onboard cameras. The G1's head is part of ``torso_link``; its RGB-D sensor sits in the
    face at ~0.43 m above the waist, looking down at the workspace in front of the robot."""

    head: CameraPlacement = field(
        default_factory=lambda: CameraPlacement("torso_link", (0.085, 0.0, 0.43), _pitched(42.0), fovy=65.0)
    )
    # On the thumb-side (top) edge of each wrist, looking past the fingers into the space in front
    # of the palm, where a grasped object sits.
    left_wrist: CameraPlacement = field(default_factory=lambda: _wrist_camera("left"))
    right_wrist: CameraPlacement = field(default_factory=lambda: _wrist_camera("right"))


def _wrist_camera(side: str) -> CameraPlacement:
    n = -1.0 if side == "left" else 1.0  # the palm faces the body's midline
    return CameraPlacement(
        f"{side}_wrist_yaw_link", (0.03, n * 0.01, 0.06), (1.0, n * 0.22, -0.3), up=(0.0, 0.0, 1.0), fovy=75.0
    )


def add_camera(spec: mujoco.MjSpec, name: str, placement: CameraPlacement) -> None:
    """Add ``placement`` as camera ``name``; the parent body must exist in ``spec``."""
    parent = spec.worldbody if placement.body == "world" else spec.body(placement.body)
    if parent is None:
        raise ConfigError(f"cameras.{name}.body", placement.body, "a body of the model")
    cam = parent.add_camera(name=name, pos=list(placement.pos), fovy=placement.fovy)
    cam.alt.type = mujoco.mjtOrientation.mjORIENTATION_XYAXES
    cam.alt.xyaxes = placement.xyaxes()
