"""Closed-loop navigation to a planar goal pose on the velocity policy, and the safety hook."""

import math

import pytest

from roboassist_vla.control import (
    NavigationConfig,
    NavigationFailed,
    PathFollower,
    Pose2D,
    VelocityCommand,
    WholeBodyCommand,
    WholeBodyController,
    go_to,
)
from roboassist_vla.control.navigation import wrap_angle
from roboassist_vla.control.whole_body_controller import BaseState

TOLERANCE = NavigationConfig()


def at(x, y, yaw):
    return BaseState(x=x, y=y, yaw=yaw, vx=0.0, vy=0.0, yaw_rate=0.0, time=0.0)


def test_follower_turns_before_it_walks_to_a_goal_behind():
    command = PathFollower(Pose2D(-2.0, 0.0, math.pi)).command(at(0.0, 0.0, 0.0))
    assert abs(command.yaw_rate) == pytest.approx(TOLERANCE.max_yaw_rate)
    assert command.vx == pytest.approx(0.0, abs=1e-9)


def test_follower_aligns_holonomically_near_the_goal():
    follower = PathFollower(Pose2D(0.1, 0.2, 0.0))
    command = follower.command(at(0.0, 0.0, 0.0))
    assert command.vx > 0 and command.vy > 0 and command.yaw_rate == 0.0
    rotated = PathFollower(Pose2D(0.1, 0.0, math.pi / 2)).command(at(0.0, 0.0, math.pi / 2))
    assert rotated.vy < 0 and abs(rotated.vx) < 1e-9  # +x in the world is -y for a robot facing +y


def test_follower_stops_at_the_goal_and_counts_settling():
    follower = PathFollower(Pose2D(1.0, 1.0, 0.5), cfg=NavigationConfig(settle_ticks=3))
    for _ in range(3):
        assert follower.command(at(1.01, 1.0, 0.5)).is_stand_still
    assert follower.arrived


def test_follower_passes_waypoints_in_order():
    follower = PathFollower(Pose2D(2.0, 0.0, 0.0), waypoints=[(1.0, 1.0)])
    command = follower.command(at(0.0, 0.0, math.pi / 4))
    assert command.vx > 0 and abs(command.yaw_rate) < 1e-6  # heading straight at the waypoint
    follower.command(at(0.9, 0.95, math.pi / 4))
    assert follower.waypoints == []


@pytest.mark.parametrize(("seed", "goal"), [(0, Pose2D(2.0, 0.0, 0.0)), (1, Pose2D(1.2, 1.6, math.pi / 2))])
def test_walks_to_a_goal_pose_2_m_away(controller, data, seed, goal):
    controller.reset(data, seed=seed)
    result = go_to(controller, data, goal, timeout=15.0, strict=True)
    state = controller.base_state(data)
    assert math.hypot(state.x - goal.x, state.y - goal.y) <= TOLERANCE.position_tolerance
    assert abs(wrap_angle(state.yaw - goal.yaw)) <= TOLERANCE.heading_tolerance
    assert result.arrived and result.duration < 15.0


def test_every_command_passes_through_the_regulator(walking_stage, data, policy_files):
    model, names = walking_stage
    seen = []

    def stop_everything(v_nom, state):
        seen.append((v_nom, state))
        return VelocityCommand()

    halted = WholeBodyController(model, names, regulate=stop_everything)
    halted.reset(data, seed=0)
    with pytest.raises(NavigationFailed, match="did not reach goal"):
        go_to(halted, data, Pose2D(1.0, 0.0, 0.0), timeout=2.0, strict=True)
    assert len(seen) == 100 and seen[0][0].vx > 0  # navigation asked to move every tick
    assert abs(halted.base_state(data).x) < 0.1  # and the regulator kept the robot in place


def test_regulated_command_is_what_the_policy_gets(walking_stage, data, policy_files):
    model, names = walking_stage
    half = WholeBodyController(model, names, regulate=lambda v, s: v.scaled(0.5))
    half.reset(data)
    report = half.step(data, WholeBodyCommand(VelocityCommand(0.4, 0.1, 0.2)))
    assert (report.command.vx, report.command.vy, report.command.yaw_rate) == (0.2, 0.05, 0.1)
