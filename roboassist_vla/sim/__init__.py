"""Simulation: G1 robot model, hands, cameras, stages/scenes and offscreen rendering (MuJoCo).

Importing this package chooses MuJoCo's offscreen GL backend (EGL, else OSMesa) and exports it as
``MUJOCO_GL``; MuJoCo reads that variable once, at import, so where ``mujoco`` was imported first
the choice is bound into it (see :func:`roboassist_vla.sim.gl_backend.ensure_gl_backend`).
"""

from roboassist_vla.sim.exceptions import RenderBackendError
from roboassist_vla.sim.gl_backend import ensure_gl_backend

try:
    GL_BACKEND: str | None = ensure_gl_backend()
except RenderBackendError:
    # Physics needs no GL; CameraRenderer raises when a context cannot be made.
    GL_BACKEND = None
