"""HandoverEnv for a two-hand class: the 26-number layout, the two-hand start and receipt, and the
two-hand handover predicate on states built directly (the object placed kinematically, then
mj_forward), plus the pure box distance it uses."""

import mujoco
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from roboassist_vla.envs.predicates import (
    HANDOVER_HOLD_STEPS,
    RETRACT_CLEARANCE,
    box_distance,
    two_hand_handover_check,
)
from roboassist_vla.envs.tasks import HandoverEnv
from roboassist_vla.envs.two_hand_start import TwoHandHeldStart
from roboassist_vla.sim.exceptions import ConfigError
from roboassist_vla.sim.scene.contacts import touching

BOX = "aluminum_box"


@pytest.fixture(scope="module")
def box_env():
    env = HandoverEnv(BOX, obs_type="state")
    yield env
    env.close()


def test_a_two_hand_handover_drives_both_arms_from_a_two_hand_start(box_env):
    env = box_env
    assert env.layout.arms == "both" and env.action_space.shape == (26,) and env.receiving_hands == 2
    with pytest.raises(ConfigError, match=r"env\.arms"):
        HandoverEnv(BOX, arms="right", obs_type="state")
    env.reset(seed=1)
    assert isinstance(env.held_start, TwoHandHeldStart)
    _, geoms = env.object_ids(BOX)
    for side in ("left", "right"):
        assert touching(env.data, geoms, env.hand_geoms(side)), side
    np.testing.assert_allclose(env.zone.center, env.surgeon.handover_zone(2).center)
    check = env._check()
    assert not (check.success or check.released or check.retracted or check.on_both_hands)


def _box_on_the_surgeons_hands(env, lift=0.0):
    """The surgeon's hands held out, the box lying on both palms (1 mm into their surfaces, tilted with
    them) over the midpoint of the palm sites, its handles across the corridor, then ``lift`` m higher
    (world z)."""
    m, d = env.model, env.data
    env.surgeon.apply(d, env._script.pose_at(10.0))
    mujoco.mj_forward(m, d)
    sites = [d.site(env.scene.surgeon.palm_sites[side]) for side in ("left", "right")]
    normal = np.mean([site.xmat.reshape(3, 3)[:, 0] for site in sites], axis=0)
    normal /= np.linalg.norm(normal)
    across = np.array([-np.sin(env.zone.yaw), np.cos(env.zone.yaw), 0.0])
    across -= normal * (across @ normal)
    across /= np.linalg.norm(across)
    rotation = np.column_stack([across, np.cross(normal, across), normal])
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, rotation.reshape(-1))
    centre = np.mean([site.xpos for site in sites], axis=0)
    pos = centre + normal * (env.scene.objects[BOX].cls.rest_height - 0.001) + np.array([0.0, 0.0, lift])
    joint = m.joint(env.scene.objects[BOX].joint)
    d.qpos[m.jnt_qposadr[joint.id] :][:7] = [*pos, *quat]
    mujoco.mj_forward(m, d)


def _check(env, held_before):
    body, geoms = env.object_ids(BOX)
    hands = (env.surgeon_hand_geoms["left"], env.surgeon_hand_geoms["right"])
    return two_hand_handover_check(
        env.data, body, geoms, env._held_half, env.holding_geoms(), env._palm_sites, hands,
        env.surgeon_geoms, env.zone, False, held_before,
    )  # fmt: skip


def test_the_predicate_needs_both_hands_a_retracted_robot_and_the_hold_time(box_env):
    env = box_env
    env.reset(seed=1)
    _box_on_the_surgeons_hands(env)
    check = _check(env, HANDOVER_HOLD_STEPS - 1)
    assert check.on_both_hands and check.released and check.retracted and check.in_zone, check
    assert check.success and check.held_steps == HANDOVER_HOLD_STEPS
    assert not _check(env, 0).success  # delivered, but not yet for the hold time
    _box_on_the_surgeons_hands(env, lift=0.06)  # above the hands (and the forearms): nothing holds it
    assert not _check(env, HANDOVER_HOLD_STEPS - 1).on_both_hands
    # A robot palm within the clearance of the box counts as not retracted.
    _box_on_the_surgeons_hands(env)
    palm = env.data.site_xpos[env._palm_sites[0]].copy()
    joint = env.model.joint(env.scene.objects[BOX].joint)
    env.data.qpos[env.model.jnt_qposadr[joint.id] :][:3] = palm + np.array([0.0, 0.0, 0.08])
    mujoco.mj_forward(env.model, env.data)
    assert not _check(env, HANDOVER_HOLD_STEPS - 1).retracted


@settings(max_examples=60, deadline=None)
@given(
    point=st.tuples(*[st.floats(-1.0, 1.0)] * 3),
    yaw=st.floats(-np.pi, np.pi),
    half=st.tuples(*[st.floats(0.01, 0.3)] * 3),
)
def test_box_distance_is_the_gap_to_the_nearest_point_of_the_box(point, yaw, half):
    c, s = np.cos(yaw), np.sin(yaw)
    rotation = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    center = np.array([0.2, -0.1, 0.9])
    local = np.asarray(point)
    world = center + rotation @ local
    d = box_distance(world, center, rotation, np.asarray(half))[0]
    nearest = np.clip(local, -np.asarray(half), np.asarray(half))  # == local inside: distance 0
    assert d == pytest.approx(float(np.linalg.norm(local - nearest)), abs=1e-9)
    assert d >= 0.0
    assert RETRACT_CLEARANCE > 0.03  # beyond the palm sites' 2-3 cm from the object at the grasp
