"""Success predicates on states built directly (objects placed kinematically, then mj_forward)."""

import mujoco
import numpy as np
import pytest

from roboassist_vla.envs.predicates import HANDOVER_HOLD_STEPS, LIFT_HEIGHT
from roboassist_vla.sim.hands.inspire import InspireGeometry


def _set_object(env, name, pos, quat=(1.0, 0.0, 0.0, 0.0), vel=None):
    m, d = env.model, env.data
    joint = m.joint(env.scene.objects[name].joint)
    d.qpos[m.jnt_qposadr[joint.id] :][:7] = [*pos, *quat]
    d.qvel[m.jnt_dofadr[joint.id] :][:6] = 0.0 if vel is None else vel
    mujoco.mj_forward(m, d)


def _arm_at_zero(env):
    m, d = env.model, env.data
    for j in env.layout.arm_joints():
        d.qpos[m.jnt_qposadr[m.joint(j).id]] = 0.0
    mujoco.mj_forward(m, d)


def _against_right_palm(env, z, radius=0.033):
    """A point at height ``z`` whose cylinder of ``radius`` overlaps the right palm by 2 mm."""
    palm = env.data.geom("right_hand_palm_geom")
    normal = palm.xmat.reshape(3, 3)[:, 1]
    xy = (palm.xpos + normal * (InspireGeometry().palm_half[1] + radius - 0.002))[:2]
    return (*xy, z)


@pytest.fixture
def grasp(grasp_env):
    grasp_env.reset(seed=0)
    _arm_at_zero(grasp_env)
    rest_z = grasp_env.sample.objects["bottle"].pos[2] - 0.001
    return grasp_env, rest_z


def test_grasp_true_when_lifted_and_touching_only_the_hand(grasp):
    env, rest_z = grasp
    _set_object(env, "bottle", _against_right_palm(env, rest_z + 0.06))
    check = env._check()
    assert check.touches_hand and check.other_contacts == 0 and check.lift == pytest.approx(0.06)
    assert check.success and env._info()["is_success"]


def test_grasp_false_at_4_cm(grasp):
    env, rest_z = grasp
    _set_object(env, "bottle", _against_right_palm(env, rest_z + 0.04))
    check = env._check()
    assert check.touches_hand and not check.success and check.lift < LIFT_HEIGHT


def test_grasp_false_when_still_on_the_table(grasp):
    env, rest_z = grasp
    _set_object(env, "bottle", _against_right_palm(env, rest_z - 0.0005))
    check = env._check()
    assert check.touches_hand and check.other_contacts >= 1 and not check.success


def test_grasp_false_when_lifted_but_not_in_the_hand(grasp):
    env, rest_z = grasp
    x, y, _ = _against_right_palm(env, 0.0)
    _set_object(env, "bottle", (x + 0.3, y, rest_z + 0.1))
    assert not env._check().touches_hand and not env._check().success


def test_grasp_false_when_also_touching_another_object(grasp):
    env, rest_z = grasp
    pos = _against_right_palm(env, rest_z + 0.06)
    _set_object(env, "bottle", pos)
    # A cup pressed against the bottle's far side, floating at the same height.
    palm = env.data.geom("right_hand_palm_geom")
    away = palm.xmat.reshape(3, 3)[:, 1]
    _set_object(env, "blue_capped_cup", (np.array(pos) + away * (0.033 + 0.035 - 0.002)).tolist())
    check = env._check()
    assert check.touches_hand and check.other_contacts >= 1 and not check.success


def _on_handover_table(env, xy):
    table = env.sample.tables["handover_table"]
    return (*xy, table.height + env.scene.objects["gauze"].cls.rest_height - 0.0005)


def test_place_true_at_rest_in_the_target_area_released(place_env):
    env = place_env
    env.reset(seed=1)
    _set_object(env, "gauze", _on_handover_table(env, env.target_area().center))
    check = env._check()
    assert check.in_area and check.on_table and check.at_rest and check.released and check.success


def test_place_false_when_still_in_the_hand(place_env):
    env = place_env
    env.reset(seed=1)
    check = env._check()
    assert not check.released and not check.success


def test_place_false_outside_the_target_area(place_env):
    env = place_env
    env.reset(seed=1)
    x, y = env.target_area().center
    _set_object(env, "gauze", _on_handover_table(env, (x + 0.25, y)))
    check = env._check()
    assert check.on_table and not check.in_area and not check.success


def test_place_false_while_sliding(place_env):
    env = place_env
    env.reset(seed=1)
    _set_object(env, "gauze", _on_handover_table(env, env.target_area().center), vel=[0.1, 0, 0, 0, 0, 0])
    check = env._check()
    assert not check.at_rest and not check.success


def test_place_false_on_the_wrong_table(place_env):
    env = place_env
    env.reset(seed=1)
    table = env.sample.tables["sterile_table"]
    _set_object(env, "gauze", (table.center[0], table.center[1] + 0.25, table.height + 0.0075))
    assert not env._check().success


def _on_surgeon_palm(env, pose_time=10.0):
    env.surgeon.apply(env.data, env._script.pose_at(pose_time))
    mujoco.mj_forward(env.model, env.data)
    site = env.data.site(env.scene.surgeon.palm_sites["right"])
    normal = site.xmat.reshape(3, 3)[:, 0]
    pos = site.xpos + normal * (env.scene.objects["gauze"].cls.rest_height - 0.0005)
    _set_object(env, "gauze", pos.tolist())


def test_handover_true_once_the_surgeon_holds_it(handover_env):
    env = handover_env
    obs, _ = env.reset(seed=2)
    assert env._info()["d_t"] > 0.0  # the robot's station is outside Ω_op
    _on_surgeon_palm(env)
    check = env._check()
    assert check.in_zone and check.on_surgeon_hand and check.released and not check.success  # not held yet
    env.time = 10.0  # the surgeon's script at the receiving pose _on_surgeon_palm used
    hold = np.concatenate([obs["agent_pos"][:7], np.zeros(6)])
    for step in range(HANDOVER_HOLD_STEPS):
        _, _, terminated, _, info = env.step(hold.astype(np.float32))
        assert info["check"]["held_steps"] == step + 1
    assert terminated and info["is_success"]  # held on the palm for the whole hold time


def test_handover_false_when_the_robot_entered_omega_outside_the_corridor(handover_env):
    env = handover_env
    env.reset(seed=2)
    _on_surgeon_palm(env)
    env._violated = True
    assert not env._check().success


def test_handover_false_when_still_on_the_robots_hand(handover_env):
    env = handover_env
    env.reset(seed=2)
    check = env._check()
    assert not check.released and not check.on_surgeon_hand and not check.success


def test_handover_false_outside_the_zone(handover_env):
    env = handover_env
    env.reset(seed=2)
    _on_surgeon_palm(env, pose_time=0.0)  # the surgeon is still working at the table
    check = env._check()
    assert check.on_surgeon_hand and not check.in_zone and not check.success


def test_omega_violation_is_recorded_when_the_robot_walks_into_the_surgeon(handover_env):
    from roboassist_vla.envs.predicates import omega_violation

    env = handover_env
    env.reset(seed=2)
    points = env.data.xpos[env._robot_bodies]
    assert not omega_violation(env.omega, env.zone, points)
    inside = points.copy()
    inside[:, :2] = env.surgeon.xy + np.array([0.05, 0.0]) * np.ones((len(points), 1))
    assert omega_violation(env.omega, env.zone, inside)
