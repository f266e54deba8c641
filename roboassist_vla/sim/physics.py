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


# MuJoCo's noslip post-pass over the friction dimensions (iterations per physics step) measured for the
# deployment world (see :func:`enable_noslip`).
NOSLIP_ITERATIONS = 10


def enable_noslip(model: mujoco.MjModel, iterations: int = NOSLIP_ITERATIONS) -> None:
    """Turn on MuJoCo's noslip pass in a compiled ``model`` (``--noslip_iterations`` of a deployment).

    MuJoCo's soft contacts let an object held by friction creep out of a grasp even far inside the
    friction cone (the regularised friction force needs some slip velocity to build up). The
    instrument's lateral pinch (two fingertip contacts at the bar's top edges, ~10 N squeeze against
    0.7 N of weight) crept 3 mm out of the fingers in 1.4 s of walking and fell (bench/carry.py,
    seeds 0-9, row [instrument, gauze]: held after transport 0/5); with the noslip pass the
    instrument was grasped 9/10 and held after transport 7/9, the gauze held 9/9 (tests/sim/
    test_contact_creep.py: a pinched bar sinks 1 µm in 2 s instead of 0.8 mm). Friction coefficients
    are unchanged. Off by default everywhere (``DeploymentConfig.noslip_iterations``): in the
    per-skill envs the claw pinch from the table lifts less often with it (GraspEnv seeds 0-23:
    instrument claw 6/11 vs 10/11, syringe claw 8/11 vs 11/11; the lateral pinches 13/13 either way),
    in the deployment the gauze handover's move over the surgeon's palm stalls with it (seed 0), and
    a physics step of the deployment world takes ~2.3x longer.
    """
    if iterations < 0:
        raise ValueError(f"noslip iterations={iterations} must be >= 0")
    model.opt.noslip_iterations = iterations
