"""L3 on the walking G1 (RL locomotion policy): a force spike while walking stops the robot and holds it.

The default e^O threshold (6 sign changes in 25 ticks) was raised from 4 after measuring this
walking policy (0.3 and 0.5 m/s): knees and ankles reverse 4 times within the 25-tick window above
0.5 and 1.0 rad/s, so 4 latched every walk; the last test keeps that from coming back.
"""

import mujoco
import numpy as np
import pytest

from roboassist_vla.control import VelocityCommand, WholeBodyCommand, WholeBodyController
from roboassist_vla.control.whole_body_controller import UPPER_BODY_JOINTS
from roboassist_vla.runtime.sim_faults import ForceSpike
from roboassist_vla.runtime.supervised_whole_body import SupervisedWholeBody
from roboassist_vla.safety import SafetyConfig
from roboassist_vla.safety import fault_injection as fi
from roboassist_vla.safety.clearance import Disc, ProtectedRegion
from roboassist_vla.sim.robot import G1_BODY_JOINTS, G1Config
from roboassist_vla.sim.stage import StageConfig, build_stage

FAR_REGION = ProtectedRegion((Disc(np.array([10.0, 0.0]), 0.5),))  # L1 stays at α = 1
WALKING_CFG = SafetyConfig()
FORWARD = WholeBodyCommand(VelocityCommand(vx=0.5))
TRIGGER = 100


@pytest.fixture(scope="module")
def stage():
    return build_stage(StageConfig(robot=G1Config(onboard_cameras=False)))


def _walk(stage, cfg, l3=True, spike=True, ticks=250):
    model, names = stage
    data = mujoco.MjData(model)
    controller = WholeBodyController(model, names)
    controller.reset(data, seed=0)
    sup = SupervisedWholeBody(controller, FAR_REGION, cfg, l3=l3)
    if spike:
        column = sup.proprioception.link_index("right_elbow_link")
        trace = fi.force_spike(ticks, len(sup.proprioception.link_names), column, TRIGGER, 1, 320.0)
        sup.faults = [ForceSpike(model, trace, column, "right_elbow_link", (0.0, 1.0, 0.0))]
    xs, out = [], []
    for _ in range(ticks):
        out.append(sup.step(data, FORWARD))
        xs.append(controller.base_state(data).x)
    return sup, data, np.array(xs), out


def test_force_spike_while_walking_stops_and_holds_the_robot(stage):
    sup, _, xs, ticks = _walk(stage, WALKING_CFG)
    assert not any(t.status.latched for t in ticks[: TRIGGER + 1])  # walking itself trips nothing
    assert ticks[TRIGGER + 1].status.terminate_skill and "e^F" in ticks[TRIGGER + 1].status.reason
    after = ticks[TRIGGER + 1 :]
    assert all(not t.result.accepted and t.report.command.is_stand_still for t in after)  # zero base velocity
    hold = sup.supervisor.hold_posture
    upper = [G1_BODY_JOINTS.index(j) for j in UPPER_BODY_JOINTS]
    np.testing.assert_allclose(
        after[-1].report.q_target[upper], hold[upper]
    )  # upper body at the hold posture
    assert xs[TRIGGER + 1] > 0.5 and abs(xs[-1] - xs[-51]) < 0.05  # it had walked, now it stands still


def test_without_l3_the_walking_robot_is_not_stopped(stage):
    _, _, xs, ticks = _walk(stage, WALKING_CFG, l3=False)
    assert any(t.status.e_force for t in ticks) and all(t.result.accepted for t in ticks)
    assert xs[-1] - xs[-51] > 0.3


def test_default_oscillation_threshold_lets_the_robot_walk(stage):
    _, _, _, ticks = _walk(stage, SafetyConfig(), spike=False, ticks=150)
    assert not any(t.status.latched for t in ticks)
