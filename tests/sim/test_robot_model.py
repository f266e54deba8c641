"""The G1 + hands model: structure, masses, hand actuation, determinism (real MuJoCo)."""

import mujoco
import numpy as np
import pytest

from roboassist_vla.sim.hands.inspire import FINGERS, InspireGeometry
from roboassist_vla.sim.robot import G1_BODY_JOINTS, G1Config
from roboassist_vla.sim.stage import StageConfig, build_stage


def test_body_joints_follow_the_g1_29dof_order(stage):
    model, _names = stage
    assert len(G1_BODY_JOINTS) == 29
    assert G1_BODY_JOINTS[:6] == tuple(
        f"left_{j}_joint" for j in ("hip_pitch", "hip_roll", "hip_yaw", "knee", "ankle_pitch", "ankle_roll")
    )
    assert G1_BODY_JOINTS[12:15] == ("waist_yaw_joint", "waist_roll_joint", "waist_pitch_joint")
    assert (
        G1_BODY_JOINTS[15] == "left_shoulder_pitch_joint"
        and G1_BODY_JOINTS[22] == "right_shoulder_pitch_joint"
    )
    assert G1_BODY_JOINTS[-1] == "right_wrist_yaw_joint"
    # The model's first 29 actuators drive exactly those joints, in that order.
    for i, joint in enumerate(G1_BODY_JOINTS):
        assert model.actuator(i).name == joint
        assert model.joint(int(model.actuator_trnid[i, 0])).name == joint


def test_each_hand_has_six_inspire_actuators(stage):
    model, names = stage
    assert model.nu == 29 + 12
    for hand in (names.left_hand, names.right_hand):
        expected = [f"{hand.side}_hand_{a}" for a in ("thumb_yaw", "thumb_flex", *FINGERS)]
        assert list(hand.actuators) == expected
        assert all(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, a) >= 0 for a in hand.actuators)
    assert names.actuators == (*G1_BODY_JOINTS, *names.left_hand.actuators, *names.right_hand.actuators)
    assert tuple(model.actuator(i).name for i in range(model.nu)) == names.actuators


def test_floating_base_model_has_free_joint():
    model, _ = build_stage(StageConfig(robot=G1Config(floating_base=True)))
    assert model.jnt_type[0] == mujoco.mjtJoint.mjJNT_FREE
    # 7 free-joint coordinates + 29 body joints + 2 x (thumb 3 + fingers 4 x 2) hand joints
    assert model.nq == 7 + 29 + 2 * 11
    assert model.nv == 6 + 29 + 2 * 11


def test_masses_are_plausible():
    rubber, _ = build_stage(StageConfig(robot=G1Config(hand="rubber")))
    inspire, _names = build_stage(StageConfig(robot=G1Config(hand="inspire")))
    body_kg = float(rubber.body_mass.sum())
    assert 31.0 <= body_kg <= 36.0  # Unitree: G1 ~35 kg with battery; the MJCF's links sum to ~33
    hand_bodies = [i for i in range(inspire.nbody) if inspire.body(i).name.startswith("left_hand_")]
    hand_kg = float(inspire.body_mass[hand_bodies].sum())
    assert 0.4 <= hand_kg <= 0.7  # Inspire RH56: ~0.54 kg
    assert inspire.body_mass.sum() == pytest.approx(body_kg + 2 * hand_kg, abs=1e-6)


def _close(model, hand, fingers: bool, thumb: bool, steps: int = 500):
    data = mujoco.MjData(model)
    ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, a) for a in hand.actuators]
    closed = model.actuator_ctrlrange[ids, 1]
    data.ctrl[ids[:2]] = closed[:2] if thumb else 0.0  # thumb yaw, thumb flexion
    data.ctrl[ids[2:]] = closed[2:] if fingers else 0.0  # index, middle, ring, little
    for _ in range(steps):  # 1 s
        mujoco.mj_step(model, data)
    return data


def test_closing_the_hand_curls_fingers_with_coupled_distal_joints(stage):
    model, names = stage
    geo = InspireGeometry()
    data = _close(model, names.right_hand, fingers=True, thumb=False)
    for finger in FINGERS:
        prox = data.joint(f"right_hand_{finger}_proximal_joint").qpos[0]
        dist = data.joint(f"right_hand_{finger}_distal_joint").qpos[0]
        assert prox > 0.9 * geo.finger_range[1]
        assert dist == pytest.approx(geo.distal_coupling * prox, abs=0.05)
    data = _close(model, names.right_hand, fingers=False, thumb=True)
    assert data.joint("right_hand_thumb_yaw_joint").qpos[0] > 0.8 * geo.thumb_yaw_range[1]


def test_a_full_fist_stops_on_its_own_thumb(stage):
    """The hand collides with itself: closing everything, the thumb meets the index finger."""
    model, names = stage
    data = _close(model, names.right_hand, fingers=True, thumb=True)
    pairs = {
        frozenset((model.geom(c.geom1).name, model.geom(c.geom2).name)) for c in data.contact[: data.ncon]
    }
    assert frozenset(("right_hand_thumb_distal_geom", "right_hand_index_distal_geom")) in pairs


def _rollout(model: mujoco.MjModel, seed: int, steps: int = 200) -> np.ndarray:
    rng = np.random.default_rng(seed)
    data = mujoco.MjData(model)
    low, high = model.actuator_ctrlrange.T
    for _ in range(steps):
        data.ctrl[:] = rng.uniform(low, high) * 0.2
        mujoco.mj_step(model, data)
    return np.concatenate([data.qpos, data.qvel])


def test_stepping_is_deterministic_for_a_seed():
    model, _ = build_stage(StageConfig(robot=G1Config(floating_base=True)))
    a, b = _rollout(model, seed=7), _rollout(model, seed=7)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, _rollout(model, seed=8))


def test_palm_sites_face_the_midline(stage, data):
    """At the zero pose the palm's grasp site lies medial of the wrist (the palm faces inward)."""
    _model, names = stage
    for hand, medial_sign in ((names.left_hand, -1.0), (names.right_hand, 1.0)):
        wrist_y = data.body(f"{hand.side}_wrist_yaw_link").xpos[1]
        site_y = data.site(hand.palm_site).xpos[1]
        assert medial_sign * (site_y - wrist_y) > 0.02


def test_inspire_hand_geoms_collide(stage):
    model, names = stage
    for hand in (names.left_hand, names.right_hand):
        for geom in hand.geoms:
            gid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, geom)
            assert model.geom_contype[gid] and model.geom_conaffinity[gid], geom


def test_closed_hand_squeezes_a_held_cylinder():
    """A cylinder welded in front of the palm: closing the fingers presses on it with real force."""
    from roboassist_vla.sim.robot import compile_spec, load_g1_spec

    spec, names = load_g1_spec(G1Config(floating_base=False))
    wrist = spec.body("right_wrist_yaw_link")
    # Fixed to the wrist so the test measures the grip, not the arm: 3 cm radius, in the fingers' sweep.
    wrist.add_geom(
        name="probe", type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[0.03, 0.06, 0],
        pos=[0.045 + 0.11, 0.04, 0], quat=[0.7071068, 0, 0.7071068, 0], contype=1, conaffinity=1,
    )  # fmt: skip
    model = compile_spec(spec)
    data = mujoco.MjData(model)
    ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, a) for a in names.right_hand.actuators]
    data.ctrl[ids] = model.actuator_ctrlrange[ids, 1]
    for _ in range(500):
        mujoco.mj_step(model, data)
    probe = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "probe")
    finger_geoms = {mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, g) for g in names.right_hand.geoms}
    force = np.zeros(6)
    total = 0.0
    for i in range(data.ncon):
        c = data.contact[i]
        if probe in (c.geom1, c.geom2) and ({c.geom1, c.geom2} & finger_geoms):
            mujoco.mj_contactForce(model, data, i, force)
            total += abs(force[0])
    assert total > 5.0, total  # N, normal force summed over finger contacts
