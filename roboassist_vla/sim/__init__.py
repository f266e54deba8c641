"""Simulation: G1 robot model, hands, cameras, stages/scenes and offscreen rendering (MuJoCo).

Importing this package chooses MuJoCo's offscreen GL backend (EGL, else OSMesa) before
``mujoco`` is imported, because MuJoCo reads ``MUJOCO_GL`` only once, at import.
"""

from roboassist_vla.sim.exceptions import RenderBackendError
from roboassist_vla.sim.gl_backend import ensure_gl_backend

try:
    GL_BACKEND: str | None = ensure_gl_backend()
except RenderBackendError:
    # Physics needs no GL; CameraRenderer raises when a context cannot be made.
    GL_BACKEND = None
