"""Palm-site IK with mink: a grid of reachable targets within 1 cm, unreachable ones reported."""

import itertools

import mujoco
import numpy as np
import pytest

from roboassist_vla.control import ArmIK, ArmIKConfig, ControlConfigError, PalmTarget, UnreachableTarget
from roboassist_vla.control.locomotion_policy import LocomotionPolicy

# Robot (pelvis) frame, m: 0.25-0.35 m in front of the pelvis, hands at and above table height.
GRID = list(itertools.product((0.25, 0.3, 0.35), (0.12, 0.22), (0.0, 0.1, 0.2)))
PALM_DOWN = (0.7071068, 0.0, 0.7071068, 0.0)  # site frame pitched 90 degrees about y


@pytest.fixture(scope="module")
def standing(walking_stage, policy_files):
    """The robot in the policy's default standing pose (kinematic: IK needs no physics)."""
    model, names = walking_stage
    data = mujoco.MjData(model)
    LocomotionPolicy(model).place_standing(data)
    return model, names, data


@pytest.mark.parametrize("side", ["left", "right"])
def test_reaches_a_grid_of_targets_within_1_cm(standing, side):
    model, names, data = standing
    ik = ArmIK(model, names)
    sign = 1.0 if side == "left" else -1.0
    for x, y, z in GRID:
        result = ik.solve(data.qpos, [PalmTarget(side, (x, sign * y, z))])
        assert result.reachable, (x, y, z, result.position_error)
        assert result.position_error[side] < 0.01
        # The answer is checked independently of the solver: forward kinematics of the joint targets.
        q = data.qpos.copy()
        for joint, angle in result.joint_targets.items():
            q[model.jnt_qposadr[model.joint(joint).id]] = angle
        reached = ik.palm_pose(q, side).translation()
        assert np.linalg.norm(reached - (x, sign * y, z)) < 0.01


def test_reaches_both_palms_with_orientation(standing):
    model, names, data = standing
    ik = ArmIK(model, names)
    targets = [PalmTarget("right", (0.3, -0.15, 0.1), PALM_DOWN), PalmTarget("left", (0.3, 0.15, 0.1))]
    result = ik.solve(data.qpos, targets)
    assert result.reachable
    assert result.orientation_error["right"] < 0.05 and result.position_error["left"] < 0.01
    assert set(result.joint_targets) == {j for side in ("left", "right") for j in ik.active_joints([side])}


def test_reports_and_raises_on_an_unreachable_target(standing):
    model, names, data = standing
    ik = ArmIK(model, names)
    far = PalmTarget("right", (1.0, -0.2, 0.1))
    result = ik.solve(data.qpos, [far])
    assert result.unreachable == ("right",)
    assert result.position_error["right"] > 0.3
    with pytest.raises(UnreachableTarget, match="right_hand_grasp_site unreachable"):
        ik.solve(data.qpos, [far], strict=True)


def test_the_waist_extends_the_reach(standing):
    model, names, data = standing
    target = [PalmTarget("right", (0.5, -0.2, 0.1))]
    assert not ArmIK(model, names).solve(data.qpos, target).reachable
    with_waist = ArmIK(model, names, ArmIKConfig(use_waist=True)).solve(data.qpos, target)
    assert with_waist.reachable and "waist_pitch_joint" in with_waist.joint_targets


def test_a_seed_outside_the_joint_range_is_clipped(standing):
    model, names, data = standing
    q = data.qpos.copy()
    elbow = model.joint("right_elbow_joint")
    q[model.jnt_qposadr[elbow.id]] = elbow.range[1] + 0.01  # settled joints can sit a hair out of range
    result = ArmIK(model, names).solve(q, [PalmTarget("right", (0.3, -0.15, 0.1))])
    assert result.reachable


def test_delta_target_moves_the_current_palm_pose(standing):
    model, names, data = standing
    ik = ArmIK(model, names)
    now = ik.palm_pose(data.qpos, "left").translation()
    target = ik.delta_target(data.qpos, "left", (0.05, 0.0, 0.1))
    np.testing.assert_allclose(target.position, now + np.array([0.05, 0.0, 0.1]))
    assert ik.solve(data.qpos, [target]).reachable


def test_target_validation():
    with pytest.raises(ControlConfigError):
        PalmTarget("middle", (0.3, 0.0, 0.1))
    with pytest.raises(ControlConfigError):
        PalmTarget("left", (0.3, 0.0, 0.1), (1.0, 1.0, 0.0, 0.0))
