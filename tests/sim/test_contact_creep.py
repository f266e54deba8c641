"""A bar pinched at its top edges by two fingertips stays put under the project's physics options.

The surgical instrument's lateral pinch (``grasping/styles.py``) holds the 8 mm tall bar between two
fingertips whose 8-9 mm radius exceeds the bar's half height, so they touch it only at its top edges,
with ~5 N each against 0.7 N of weight: far inside the friction cone (1.2 x 10 N). Under MuJoCo's soft
contacts alone such a hold creeps (the regularised friction force needs a slip velocity to build up):
the carried instrument slid out of the walking G1's hand within 0.5-2.7 s (bench/carry.py, 0/5 held).
:func:`~roboassist_vla.sim.physics.enable_noslip` (a deployment's ``--noslip_iterations``) removes the
creep; the instrument's stiff contact (``ObjectClass.stiff_contact``, on by default) cuts it ~24x at no
cost per step. Real physics, a minimal scene with the same sizes, masses and friction as the instrument and
the Inspire fingertips.
"""

from __future__ import annotations

import mujoco

from roboassist_vla.sim.hands.inspire import InspireGeometry
from roboassist_vla.sim.physics import NOSLIP_ITERATIONS, set_physics_options
from roboassist_vla.sim.scene.objects import object_class, set_stiff_contact

_HALF = (0.08, 0.008, 0.004)  # the instrument's two shanks side by side: 160 x 16 x 8 mm
_SQUEEZE_N = 5.0  # each fingertip's push, about the lateral pinch's measured thumb force
_HOLD_S = 2.0  # longer than the 0.5-2.7 s the instrument stayed in the walking robot's hand


def _pinch_drop(noslip: bool, stiff: bool = False) -> float:
    """How far (m) the pinched bar sinks in the fingertips over ``_HOLD_S``."""
    geo = InspireGeometry()
    instrument = object_class("surgical_instrument")
    spec = mujoco.MjSpec()
    set_physics_options(spec, 0.002)
    spec.option.noslip_iterations = NOSLIP_ITERATIONS if noslip else 0
    bar = spec.worldbody.add_body(name="bar", pos=[0, 0, 0.5])
    bar.add_freejoint()
    geom = bar.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=list(_HALF), mass=instrument.mass,
                        friction=list(instrument.friction), condim=4)  # fmt: skip
    if stiff:  # as objects.add_object sets a stiff_contact class's geoms
        set_stiff_contact(geom)
    for side in (1.0, -1.0):
        # A fingertip pointing down, its tip's centre 1 mm below the bar's top edge (a fingertip that
        # closed on the table touches the 8 mm bar there), pushed toward the bar by a constant force.
        y = side * (_HALF[1] + geo.finger_radius)
        tip = spec.worldbody.add_body(name=f"tip{side:+.0f}", pos=[0, y, 0.5 + _HALF[2] - 0.001])
        tip.add_joint(name=f"slide{side:+.0f}", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[0, -side, 0],
                      damping=1.0)  # fmt: skip
        tip.add_geom(type=mujoco.mjtGeom.mjGEOM_CAPSULE, fromto=[0, 0, 0, 0, 0, 0.03], mass=0.015,
                     size=[geo.finger_radius, 0, 0], friction=list(geo.friction), condim=4)  # fmt: skip
        push = spec.add_actuator(name=f"push{side:+.0f}", target=f"slide{side:+.0f}")
        push.trntype = mujoco.mjtTrn.mjTRN_JOINT
        push.gainprm[0] = 1.0  # a motor: ctrl is the force, N
    model = spec.compile()
    data = mujoco.MjData(model)
    data.ctrl[:] = _SQUEEZE_N
    mujoco.mj_forward(model, data)
    bar_id = model.body("bar").id
    for _ in range(round(0.3 / model.opt.timestep)):  # the squeeze builds up, the bar seats
        mujoco.mj_step(model, data)
    start = float(data.xpos[bar_id][2])
    for _ in range(round(_HOLD_S / model.opt.timestep)):
        mujoco.mj_step(model, data)
    return start - float(data.xpos[bar_id][2])


def test_pinched_bar_does_not_creep() -> None:
    assert _pinch_drop(noslip=True) < 0.0001  # measured 1 micrometre


def test_soft_contacts_alone_let_it_creep() -> None:
    """Why the noslip pass is set: without it the same pinch lets the bar sink steadily (0.8 mm in 2 s;
    in the walking robot's hand, where sinking tips the contact normals outward, 3 mm and out)."""
    assert _pinch_drop(noslip=False) > 0.0004


def test_stiff_contact_cuts_the_creep() -> None:
    """The instrument's own contact parameters (the fingertips keep MuJoCo's defaults): 0.8 mm ->
    0.03 mm in 2 s measured, and the walking robot then carried it (bench/carry.py seeds 0-9, row
    [instrument, gauze]: held 9/10, was 0/5)."""
    assert object_class("surgical_instrument").stiff_contact
    soft, stiff = _pinch_drop(noslip=False), _pinch_drop(noslip=False, stiff=True)
    assert stiff < 0.0001
    assert stiff < soft / 10.0
