"""The seven object classes: present, plausible, and at rest on the table."""

import mujoco
import numpy as np
import pytest

from roboassist_vla.sim.exceptions import ConfigError
from roboassist_vla.sim.scene import (
    OBJECT_CLASS_NAMES,
    OperatingRoomConfig,
    build_operating_room,
    object_class,
)
from roboassist_vla.sim.scene.contacts import contact_partners

PAPER_CLASSES = ("bottle", "blue_capped_cup", "surgical_instrument", "syringe", "gauze", "surgical_drape",
                 "aluminum_box")  # fmt: skip


def test_registry_holds_the_papers_seven_classes_by_name():
    assert OBJECT_CLASS_NAMES == PAPER_CLASSES


def test_every_class_is_a_free_body_with_its_mass_in_the_scene(room):
    model, info = room
    for name in PAPER_CLASSES:
        body = model.body(info.objects[name].body)
        assert model.jnt_type[body.jntadr[0]] == mujoco.mjtJoint.mjJNT_FREE
        assert body.mass[0] == pytest.approx(object_class(name).mass)
        assert 0.01 <= body.mass[0] <= 2.0


def test_classes_differ_in_shape_or_colour():
    signatures = {(tuple(p.type for p in c.parts), c.palette[0]) for c in map(object_class, PAPER_CLASSES)}
    assert len(signatures) == len(PAPER_CLASSES)
    cup = object_class("blue_capped_cup")
    cap = next(p for p in cup.parts if p.role == "accent")
    assert cap.rgba[2] > 0.7 > cap.rgba[0]  # the cap is blue


def test_unknown_class_is_a_one_line_error_naming_the_field():
    with pytest.raises(ConfigError, match=r"scene\.objects='scalpel'"):
        OperatingRoomConfig(objects=("bottle", "scalpel"))


def test_every_object_rests_on_the_sterile_table_for_2_s():
    """Seeded spawn of all seven classes: after 2 s no object drifted > 2 mm or penetrates > 1 mm."""
    model, info = build_operating_room(seed=7)
    data = mujoco.MjData(model)
    mujoco.mj_resetData(model, data)
    mujoco.mj_forward(model, data)
    start = {n: data.body(n).xpos.copy() for n in PAPER_CLASSES}
    mujoco.mj_step(model, data, nstep=round(2.0 / model.opt.timestep))
    top = model.geom("sterile_table_top").id
    for name in PAPER_CLASSES:
        drift = np.linalg.norm(data.body(name).xpos - start[name])
        assert drift < 0.002, f"{name} drifted {drift * 1000:.1f} mm"
        geoms = np.array([model.geom(g).id for g in info.objects[name].geoms])
        assert top in contact_partners(data, geoms), f"{name} is not on the table"
    assert data.ncon == 0 or data.contact.dist[: data.ncon].min() > -0.001
