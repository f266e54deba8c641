"""Cartesian palm goals tracked in physics while the policy balances the robot; a palm driven into a
real table top stops above it when the IK keeps the hand clear of the tables."""

import mujoco
import numpy as np

from roboassist_vla.control import FixedBaseController, PalmTarget, WholeBodyCommand
from roboassist_vla.control.arm_ik import ArmIK, ArmIKConfig
from roboassist_vla.control.cartesian_arm import CartesianArmConfig, CartesianArmController

from .ik_scenes import at_table, table_tops, top_height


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


def _table_contacts(model: mujoco.MjModel, data: mujoco.MjData, top: int) -> int:
    return sum(1 for c in data.contact[: data.ncon] if top in (c.geom1, c.geom2) and c.dist < 0.0)


def test_a_palm_driven_into_a_table_stops_above_it_in_physics():
    """At the sterile table (the task scenes' mocap pelvis, joint PD, 30 fps x 16 physics steps), the
    palm is commanded 8 cm below the top: with the IK's table avoidance no forearm or hand geom
    touches the top in 1.5 s and the hand ends near the 2 cm margin; without it the hand hits the top."""
    model, scene, data0 = at_table("sterile_table")
    top = model.geom(scene.tables["sterile_table"].top_geom).id
    goal = PalmTarget("right", (0.35, -0.15, top_height(scene, "sterile_table") - 0.08))
    touched = {}
    for avoid in (True, False):
        data = mujoco.MjData(model)
        mujoco.mj_copyData(data, model, data0)
        cfg = ArmIKConfig(obstacle_geoms=table_tops(scene) if avoid else ())
        arm = CartesianArmController(ArmIK(model, scene.robot, cfg, mocap_source=data),
                                     CartesianArmConfig(max_speed=0.3, dt=1 / 30))  # fmt: skip
        body = FixedBaseController(model, scene.robot, physics_steps=16)
        body.hold(data, {})
        arm.set_goal(data.qpos, goal)
        touched[avoid] = 0
        for _ in range(45):
            result = arm.step(data.qpos)
            body.step(data, WholeBodyCommand(joint_targets=result.joint_targets))
            touched[avoid] += _table_contacts(model, data, top)
        if avoid:
            assert result.unreachable == ("right",) and 0.015 < result.clearance < 0.03
    assert touched[True] == 0 and touched[False] > 0, touched
