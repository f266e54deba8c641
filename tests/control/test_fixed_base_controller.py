"""The fixed-base body controller of the per-skill task scenes (real MuJoCo, mocap pelvis)."""

import numpy as np
import pytest

from roboassist_vla.control import (
    ControlConfigError,
    FixedBaseController,
    VelocityCommand,
    WholeBodyCommand,
)
from roboassist_vla.envs.tasks import GraspEnv


@pytest.fixture(scope="module")
def env():
    env = GraspEnv("bottle", obs_type="state")
    env.reset(seed=0)
    yield env
    env.close()


def test_task_envs_drive_the_robot_through_the_fixed_base_controller(env):
    assert isinstance(env.controller, FixedBaseController)
    env.reset(seed=0)
    joint = "right_elbow_joint"
    adr = env.model.joint(joint).qposadr[0]
    target = float(env.data.qpos[adr]) + 0.3
    thumb = env.layout.hand_actuators()[1]
    for _ in range(15):  # 0.5 s
        report = env.controller.step(env.data, WholeBodyCommand(joint_targets={joint: target},
                                                                hand_targets={thumb: 0.4}))  # fmt: skip
    assert env.data.qpos[adr] == pytest.approx(target, abs=0.02)
    assert env.data.ctrl[env.model.actuator(thumb).id] == pytest.approx(0.4)
    assert report.q_target[env.controller.pd.joint_index[joint]] == pytest.approx(target)
    # Joints not commanded keep their last targets: the knee does not move.
    knee = env.model.joint("left_knee_joint").qposadr[0]
    before = float(env.data.qpos[knee])
    env.controller.step(env.data, WholeBodyCommand())
    assert env.data.qpos[knee] == pytest.approx(before, abs=1e-3)


def test_the_fixed_base_refuses_what_it_cannot_do(env):
    with pytest.raises(ControlConfigError, match="base_velocity"):
        env.controller.step(env.data, WholeBodyCommand(base_velocity=VelocityCommand(vx=0.2)))
    with pytest.raises(ControlConfigError, match="joint_targets='elbow'"):
        env.controller.step(env.data, WholeBodyCommand(joint_targets={"elbow": 0.1}))
    with pytest.raises(ControlConfigError, match="hand_targets='thumb'"):
        env.controller.step(env.data, WholeBodyCommand(hand_targets={"thumb": 0.1}))
    with pytest.raises(ControlConfigError, match="physics_steps"):
        FixedBaseController(env.model, env.scene.robot, physics_steps=0)


def test_a_floating_base_needs_the_whole_body_controller(walking_stage):
    model, names = walking_stage
    with pytest.raises(ControlConfigError, match=r"robot\.floating_base"):
        FixedBaseController(model, names)


def test_the_env_step_is_the_controller_step(env):
    """One env step = one controller tick of n_substeps physics steps under the action's targets."""
    env.reset(seed=1)
    action = np.concatenate([env._state()[:7], np.zeros(6)])
    action[3] += 0.2
    action = action.astype(np.float32)
    env.step(action)
    q_env = env.data.qpos.copy()
    env.reset(seed=1)
    env.surgeon.apply(env.data, env._script.pose_at(env.control_dt))  # what the env does before physics
    env.controller.step(
        env.data, env.command(np.clip(action.astype(np.float64), env.action_space.low, env.action_space.high))
    )
    np.testing.assert_array_equal(q_env[: env.model.nq], env.data.qpos)
