"""Cartesian palm goals tracked in physics while the policy balances the robot."""

import numpy as np

from roboassist_vla.control import PalmTarget, WholeBodyCommand
from roboassist_vla.control.arm_ik import ArmIK
from roboassist_vla.control.cartesian_arm import CartesianArmConfig, CartesianArmController


def test_palms_reach_their_goals_in_physics_and_the_robot_stays_up(controller, data, walking_stage):
    model, names = walking_stage
    arm = CartesianArmController(ArmIK(model, names), CartesianArmConfig(max_speed=0.25))
    controller.reset(data, seed=0)
    arm.set_goal(data.qpos, PalmTarget("right", (0.3, -0.2, 0.1)))
    arm.set_goal(data.qpos, PalmTarget("left", (0.3, 0.2, 0.1)))
    goals = {side: arm.goals[side].translation() for side in ("left", "right")}
    previous = {side: arm.commanded[side].translation() for side in goals}
    for _ in range(125):
        result = arm.step(data.qpos)
        for side in goals:  # the commanded palm moves at most max_speed * dt per tick
            now = arm.commanded[side].translation()
            assert np.linalg.norm(now - previous[side]) <= 0.25 * 0.02 + 1e-9
            previous[side] = now
        controller.step(data, WholeBodyCommand(joint_targets=result.joint_targets))
    assert all(arm.at_goal(side) for side in goals)
    for side, goal in goals.items():
        palm = data.site_xpos[model.site(f"{side}_hand_grasp_site").id]
        assert np.linalg.norm(palm - goal) < 0.015, (side, palm - goal)
    assert controller.policy.base_height_and_tilt(data)[0] > 0.7


def test_move_by_is_relative_to_the_current_palm(controller, data, walking_stage):
    model, names = walking_stage
    arm = CartesianArmController(ArmIK(model, names))
    controller.reset(data)
    start = arm.palm_in_world(data.qpos, "left").translation()
    arm.move_by(data.qpos, "left", (0.0, 0.0, 0.1))
    np.testing.assert_allclose(arm.goals["left"].translation(), start + np.array([0.0, 0.0, 0.1]), atol=1e-9)
    arm.release("left")
    assert arm.goals == {}
    assert arm.step(data.qpos).joint_targets == {}  # nothing commanded: the policy keeps the arms
