"""The ONNX locomotion policy on our G1 (Inspire hands) in real MuJoCo physics."""

import math

import numpy as np
import pytest

from roboassist_vla.control import (
    ControlConfigError,
    LocomotionConfig,
    RobotFell,
    VelocityCommand,
    WholeBodyCommand,
    WholeBodyConfig,
    WholeBodyController,
)

TICKS_PER_S = 50
# Inside the measured envelope (bench/control.py): shoulders pitched 0.6 rad forward of rest.
MANIPULATION_POSE = {
    **{f"{s}_shoulder_pitch_joint": -0.4 for s in ("left", "right")},
    **{f"{s}_elbow_joint": 0.6 for s in ("left", "right")},
}


def run(controller, data, seconds, command=None):
    command = command or WholeBodyCommand()
    for _ in range(round(seconds * TICKS_PER_S)):
        controller.step(data, command)


@pytest.mark.parametrize("seed", [0, 1])
def test_stands_still_for_20_s(controller, data, seed):
    controller.reset(data, seed=seed)
    start = controller.base_state(data)
    run(controller, data, 20.0)
    end = controller.base_state(data)
    height, tilt = controller.policy.base_height_and_tilt(data)
    assert height > 0.7 and tilt < 0.1
    assert math.hypot(end.x - start.x, end.y - start.y) < 0.1


@pytest.mark.parametrize("seed", [2, 3])
def test_stands_20_s_with_arms_in_a_manipulation_pose(controller, data, seed):
    controller.reset(data, seed=seed)
    run(controller, data, 20.0, WholeBodyCommand(joint_targets=MANIPULATION_POSE))
    height, tilt = controller.policy.base_height_and_tilt(data)
    assert height > 0.7 and tilt < 0.15
    q = data.qpos[controller.policy.qpos_idx]
    for joint, target in MANIPULATION_POSE.items():
        assert abs(q[controller._joint_slot[joint]] - target) < 0.1  # the gravity feedforward holds the arms


def test_walks_forward_at_half_a_metre_per_second(controller, data):
    controller.reset(data, seed=0)
    run(controller, data, 5.0, WholeBodyCommand(VelocityCommand(vx=0.5)))
    state = controller.base_state(data)
    assert state.x >= 1.0  # commanded 2.5 m; the policy tracks ~75 % after a ~0.5 s start
    assert abs(state.y) < 0.3
    assert controller.policy.base_height_and_tilt(data)[1] < 0.2


def test_a_push_over_is_detected(controller, data):
    controller.reset(data, seed=0)
    run(controller, data, 0.5)
    pelvis = controller.model.body("pelvis").id
    data.xfrc_applied[pelvis, 1] = 400.0  # 400 N sideways for 0.4 s: far past what the policy rejects
    with pytest.raises(RobotFell, match="robot fell at t="):
        for tick in range(4 * TICKS_PER_S):
            if tick == 20:
                data.xfrc_applied[pelvis] = 0.0
            controller.step(data, WholeBodyCommand())
    data.xfrc_applied[:] = 0.0


def test_same_seed_same_trajectory(controller, data):
    def trajectory(seed):
        controller.reset(data, seed=seed)
        states = []
        for _ in range(40):
            controller.step(data, WholeBodyCommand(VelocityCommand(vx=0.3, yaw_rate=0.2)))
            states.append(data.qpos.copy())
        return np.array(states)

    first, again, other = trajectory(7), trajectory(7), trajectory(8)
    np.testing.assert_array_equal(first, again)
    assert not np.array_equal(first, other)


def test_gait_phase_stands_still_then_restarts(controller, data):
    policy = controller.policy
    controller.reset(data)
    policy.act(data, VelocityCommand(vx=0.3))
    np.testing.assert_allclose(policy.phase, [policy.phase_dt, math.pi + policy.phase_dt - 2 * math.pi])
    policy.act(data, VelocityCommand())
    np.testing.assert_array_equal(policy.phase, [math.pi, math.pi])
    policy.act(data, VelocityCommand(vx=0.3))
    np.testing.assert_array_equal(policy.phase, [0.0, math.pi])  # restarts at the initial phase


def test_observation_layout_follows_the_interface(controller, data):
    policy = controller.policy
    controller.reset(data)
    obs = policy.observation(data, VelocityCommand(0.3, -0.2, 0.1))[0]
    assert obs.shape == (100,)
    # actions 0:29 | base_ang_vel 29:32 | command_ang_vel 32 | command_lin_vel 33:35 | cos_phase 35:37
    # | dof_pos 37:66 | dof_vel 66:95 | projected_gravity 95:98 | sin_phase 98:100
    assert obs[32] == pytest.approx(0.1)
    np.testing.assert_allclose(obs[33:35], [0.3, -0.2], rtol=1e-6)
    np.testing.assert_allclose(obs[35:37], np.cos([0.0, math.pi]), atol=1e-6)
    np.testing.assert_allclose(obs[37:66], 0.0, atol=1e-6)  # standing exactly in the default pose
    np.testing.assert_allclose(obs[95:98], [0.0, 0.0, -1.0], atol=1e-6)


def test_commands_saturate_at_the_limits(controller):
    clipped = controller.policy.clip_command(VelocityCommand(5.0, -5.0, 5.0))
    cfg = controller.policy.cfg
    assert (clipped.vx, clipped.vy, clipped.yaw_rate) == (cfg.max_vx, -cfg.max_vy, cfg.max_yaw_rate)


def test_torques_stay_in_the_motor_ranges(controller, data):
    controller.reset(data, seed=3)
    run(controller, data, 1.0, WholeBodyCommand(VelocityCommand(vx=0.8)))
    ids = controller.policy.actuator_idx
    assert np.all(data.ctrl[ids] >= controller.model.actuator_ctrlrange[ids, 0])
    assert np.all(data.ctrl[ids] <= controller.model.actuator_ctrlrange[ids, 1])


def test_config_validation():
    with pytest.raises(ControlConfigError, match=r"locomotion\.policy"):
        LocomotionConfig(policy="dqn")
    with pytest.raises(ControlConfigError, match="fall_tilt"):
        LocomotionConfig(fall_tilt=4.0)
    with pytest.raises(ControlConfigError, match=r"VelocityCommand\.vx"):
        VelocityCommand(vx=float("nan"))


def test_kinematic_base_mode_follows_the_command_exactly(walking_stage, data, policy_files):
    model, names = walking_stage
    kinematic = WholeBodyController(model, names, WholeBodyConfig(base_mode="kinematic"))
    kinematic.reset(data)
    height = data.qpos[2]
    for _ in range(100):  # 2 s at 0.5 m/s forward while turning at 0.5 rad/s: an arc of radius 1 m
        kinematic.step(data, WholeBodyCommand(VelocityCommand(vx=0.5, yaw_rate=0.5)))
    state = kinematic.base_state(data)
    assert state.x == pytest.approx(math.sin(1.0), abs=2e-3) and state.y == pytest.approx(
        1 - math.cos(1.0), abs=2e-3
    )
    assert state.yaw == pytest.approx(1.0, abs=1e-6) and data.qpos[2] == pytest.approx(height)
    np.testing.assert_allclose(
        data.qpos[kinematic.policy.qpos_idx[:12]], kinematic.policy.default_q[:12], atol=0.05
    )
    with pytest.raises(ControlConfigError, match="base_mode"):
        WholeBodyConfig(base_mode="teleport")


def test_upper_body_gains_hold_the_arm_stiffer_under_a_load(walking_stage, data, policy_files):
    """The workflow env gives the arms the per-skill tasks' gains: a 20 N push down on the right hand
    bends the arm several times less than at the policy's trained gains (kp ~14 N m/rad)."""
    from roboassist_vla.control import PDGains

    model, names = walking_stage
    hand = model.body("right_wrist_yaw_link").id
    deviations = {}
    for label, gains in (("trained", None), ("per-skill", PDGains())):
        controller = WholeBodyController(model, names, WholeBodyConfig(upper_body_gains=gains))
        controller.reset(data, seed=0)
        command = WholeBodyCommand(joint_targets=MANIPULATION_POSE)
        run(controller, data, 1.0, command)
        data.xfrc_applied[hand, 2] = -20.0
        run(controller, data, 1.0, command)
        data.xfrc_applied[:] = 0.0
        q = data.qpos[controller.policy.qpos_idx]
        deviations[label] = max(abs(q[controller._joint_slot[j]] - t) for j, t in MANIPULATION_POSE.items()
                                if j.startswith("right"))  # fmt: skip
    assert deviations["per-skill"] < 0.5 * deviations["trained"], deviations
