"""L1 on the real walking robot: commanded straight into Ω_op, it stops at the boundary."""

import mujoco
import numpy as np
import pytest

from roboassist_vla.control import VelocityCommand, WholeBodyCommand, WholeBodyController
from roboassist_vla.runtime.approach_episode import (
    ApproachEpisodeConfig,
    report_markdown,
    run_approach_episode,
)
from roboassist_vla.runtime.navigation_safety import L1VelocityRegulator
from roboassist_vla.safety.clearance import Disc, ProtectedRegion
from roboassist_vla.safety.config import NavigationConfig
from roboassist_vla.safety.navigation_regulator import NavigationRegulator
from roboassist_vla.sim.robot import G1Config
from roboassist_vla.sim.stage import StageConfig, build_stage

# A surgeon-sized protected disc 1.6 m ahead of the robot: its boundary is 1.1 m away.
REGION = ProtectedRegion((Disc(np.array([1.6, 0.0]), 0.5),))


def _walk_straight(with_l1: bool, seconds: float = 6.0) -> tuple[float, WholeBodyController]:
    model, names = build_stage(StageConfig(robot=G1Config(onboard_cameras=False)))
    data = mujoco.MjData(model)
    l1 = L1VelocityRegulator(REGION, NavigationRegulator.from_config(NavigationConfig()))
    controller = (
        WholeBodyController(model, names, regulate=l1) if with_l1 else WholeBodyController(model, names)
    )
    controller.reset(data, seed=0)
    forward = WholeBodyCommand(VelocityCommand(vx=0.5))
    min_clearance = np.inf
    for _ in range(round(seconds * 50)):
        controller.step(data, forward)
        state = controller.base_state(data)
        min_clearance = min(min_clearance, REGION.clearance((state.x, state.y)))
    return min_clearance, controller


def test_walking_into_the_protected_region_stops_at_its_boundary():
    min_clearance, _ = _walk_straight(with_l1=True)
    assert 0.0 < min_clearance < 0.3  # slowed all the way in, never entered


def test_without_l1_the_same_command_enters_the_region():
    """The check above can fail: the unregulated robot walks straight in."""
    min_clearance, _ = _walk_straight(with_l1=False)
    assert min_clearance < -0.2


def test_too_fast_a_nominal_command_is_refused_not_clipped():
    l1 = L1VelocityRegulator(REGION, NavigationRegulator.from_config(NavigationConfig(max_speed_mps=0.5)))
    from roboassist_vla.control import BaseState
    from roboassist_vla.safety.exceptions import InvalidCommandError

    with pytest.raises(InvalidCommandError, match="exceeds max_speed_mps"):
        l1(VelocityCommand(vx=0.6), BaseState(0, 0, 0, 0, 0, 0, 0))


def test_approach_episode_in_the_operating_room_is_held_outside_omega_op():
    cfg = ApproachEpisodeConfig(walk_timeout_s=25.0, approach_timeout_s=20.0)
    report = run_approach_episode(cfg)
    walk, approach = report.legs
    assert walk.arrived and walk.position_error_m < 0.1 and not report.fell
    assert report.l3_latched_ticks == 0  # L3 supervises the whole walk (turns included) without a false stop
    assert not approach.arrived  # its goal lies inside Ω_op
    assert 0.0 < approach.min_clearance_m < cfg.l1.d_slow_m
    assert approach.slowed_ticks > 0 and approach.held_ticks >= 50
    assert approach.last_second_motion_m < 0.1
    assert "L1 held the robot outside Ω_op" in report_markdown(report, cfg)
