"""Physics options shared by every world the G1 lives in (stage, operating room, test scenes)."""

from __future__ import annotations

import mujoco


def set_physics_options(spec: mujoco.MjSpec, timestep: float) -> None:
    """Timestep (s), integrator and contact model.

    - ``implicitfast``: stable with the stiff position servos and PD gains at a 2 ms step.
    - Elliptic friction cones with ``impratio = 10``: with MuJoCo's default pyramidal cone
      (impratio 1) a 0.3 kg bottle wrapped by the Inspire hand slips out at once; with these it
      holds through a lift. The locomotion policy walks the same with either (1.96 m in 5 s at
      0.5 m/s), measured in `tests/control`.
    """
    spec.option.timestep = timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = 10.0
