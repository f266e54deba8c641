"""Choice of MuJoCo's offscreen OpenGL backend, made before ``mujoco`` is first imported.

MuJoCo reads ``MUJOCO_GL`` once, when ``import mujoco`` runs, so the choice must happen first.
There is no GPU here: both backends rasterize on the CPU with Mesa's llvmpipe. EGL (surfaceless,
``libegl1`` + ``libgl1-mesa-dri``) is the default because it is part of the base image and
renders as fast as OSMesa; OSMesa (``libosmesa6``) is the fallback. A user-set ``MUJOCO_GL`` is
always respected. ``mujoco`` may already be imported: the choice is then bound into it.
"""

from __future__ import annotations

import os
import subprocess
import sys

from roboassist_vla.sim.exceptions import RenderBackendError

PREFERRED_BACKENDS: tuple[str, ...] = ("egl", "osmesa")

# A tiny context create/destroy in a child process: a broken backend can abort the interpreter
# (missing libOSMesa, no EGL device), which must not take the caller down with it.
_PROBE = "import mujoco\nctx = mujoco.GLContext(16, 16)\nctx.make_current()\nctx.free()\n"


def backend_works(name: str, timeout_s: float = 60.0) -> bool:
    """Whether ``MUJOCO_GL=name`` can create an offscreen context on this machine."""
    env = {**os.environ, "MUJOCO_GL": name}
    env.pop("PYOPENGL_PLATFORM", None)
    try:
        result = subprocess.run(
            [sys.executable, "-c", _PROBE], env=env, capture_output=True, timeout=timeout_s, check=False
        )
    except subprocess.TimeoutExpired:
        return False
    return result.returncode == 0


def _rebind_loaded_mujoco(name: str) -> None:
    """Point an already imported ``mujoco`` at backend ``name``.

    ``import mujoco`` with ``MUJOCO_GL`` unset binds GLFW, which needs a display. Import order is
    not ours to control (isort puts ``mujoco`` before first-party imports), and
    ``mujoco.Renderer`` looks up ``mujoco.rendering.classic.gl_context.GLContext`` each time it
    makes a context, so rebinding that one name is enough.
    """
    import importlib

    from mujoco.rendering.classic import gl_context

    gl_context.GLContext = importlib.import_module(f"mujoco.{name}").GLContext


def ensure_gl_backend(preferred: tuple[str, ...] = PREFERRED_BACKENDS) -> str:
    """Set ``MUJOCO_GL`` to the first working backend of ``preferred`` unless already set.

    Returns the backend in force. The result is exported in the environment, so child processes
    (DataLoader workers, recorder subprocesses) skip the probe.

    Raises:
        RenderBackendError: none of ``preferred`` works.
    """
    chosen = os.environ.get("MUJOCO_GL", "").strip().lower()
    if chosen:
        return chosen
    for name in preferred:
        if backend_works(name):
            os.environ["MUJOCO_GL"] = name
            if "mujoco" in sys.modules:
                _rebind_loaded_mujoco(name)
            return name
    raise RenderBackendError(
        f"no offscreen OpenGL backend works (tried {', '.join(preferred)}); "
        "install libegl1 libgl1-mesa-dri or libosmesa6 (`make setup` does)"
    )
