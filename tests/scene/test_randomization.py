"""Domain randomization: one seed, one episode; different seeds, different episodes."""

import mujoco
import numpy as np
import pytest

from roboassist_vla.sim.exceptions import ConfigError
from roboassist_vla.sim.scene import RandomizationConfig, build_operating_room


def _state(seed):
    model, _ = build_operating_room(seed=seed)
    data = mujoco.MjData(model)
    mujoco.mj_resetData(model, data)
    mujoco.mj_forward(model, data)
    return model, data


def test_same_seed_gives_the_identical_scene_and_rollout():
    (m1, d1), (m2, d2) = _state(3), _state(3)
    for field in ("qpos0", "geom_rgba", "light_diffuse", "light_dir", "cam_pos", "cam_quat", "body_pos"):
        np.testing.assert_array_equal(getattr(m1, field), getattr(m2, field), err_msg=field)
    mujoco.mj_step(m1, d1, nstep=200)
    mujoco.mj_step(m2, d2, nstep=200)
    np.testing.assert_array_equal(d1.qpos, d2.qpos)


def test_different_seeds_differ_in_everything_randomized(room):
    nominal, info = room
    (m1, _), (m2, _) = _state(1), _state(2)
    assert not np.array_equal(m1.qpos0, m2.qpos0)
    cam = info.nominal.camera_id
    assert not np.allclose(m1.cam_pos[cam], m2.cam_pos[cam])
    assert not np.allclose(m1.light_dir, m2.light_dir)
    table = nominal.body("sterile_table").id
    assert not np.allclose(m1.body_pos[table], nominal.body_pos[table])
    assert np.abs(m1.body_pos[table] - nominal.body_pos[table]).max() <= 0.03 + 1e-9


def test_surgeon_height_and_arm_pose_are_drawn_in_range(room):
    _, info = room
    heights, elbows = [], []
    for seed in range(20):
        sample = info.sample(np.random.default_rng(seed))
        heights.append(sample.surgeon_height)
        elbows.append(sample.surgeon_working.right.elbow)
    assert -0.06 <= min(heights) < max(heights) <= 0.06
    assert np.ptp(elbows) > 0.02


@pytest.mark.parametrize("seed", range(0, 40, 3))
def test_objects_never_overlap_and_stay_on_the_sterile_table(room, seed):
    _, info = room
    sample = info.sample(np.random.default_rng(seed))
    table = sample.tables["sterile_table"]
    names = list(sample.objects)
    for i, a in enumerate(names):
        pa = np.array(sample.objects[a].pos[:2])
        local = table.rotation().T @ (pa - np.array(table.center))
        assert np.all(np.abs(local) <= table.half_extents - info.objects[a].cls.footprint_radius + 1e-9)
        for b in names[i + 1 :]:
            gap = np.linalg.norm(pa - np.array(sample.objects[b].pos[:2]))
            assert gap >= info.objects[a].cls.footprint_radius + info.objects[b].cls.footprint_radius - 1e-9


def test_disabled_randomization_keeps_the_nominal_world(room):
    nominal, _ = room
    from roboassist_vla.sim.scene import OperatingRoomConfig

    model, _ = build_operating_room(
        OperatingRoomConfig(randomization=RandomizationConfig(enabled=False)), seed=5
    )
    np.testing.assert_array_equal(model.cam_pos, nominal.cam_pos)
    np.testing.assert_array_equal(model.body_pos[model.body("sterile_table").id],
                                  nominal.body_pos[nominal.body("sterile_table").id])  # fmt: skip


def test_bad_range_names_the_field():
    with pytest.raises(ConfigError, match=r"randomization\.light_diffuse"):
        RandomizationConfig(light_diffuse=(0.9, 0.1))
