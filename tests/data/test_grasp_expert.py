"""The scripted grasp expert drives GraspEnv through its action space, in real physics."""

import math

import mink
import numpy as np
import pytest

from roboassist_vla.data.experts import GraspExpert, run_episode
from roboassist_vla.envs.tasks import GraspEnv
from roboassist_vla.grasping.styles import (
    GRASP_STYLES,
    grasp_frame_yaw,
    grasp_palm_pose,
    style_for,
    with_style,
)

BEST_CLASS = "bottle"
# Seeds the 50-seed benchmark (bench/experts.py) counts as successes for the best class.
GOOD_SEEDS = (1, 2)


@pytest.fixture(scope="module")
def env():
    env = GraspEnv(BEST_CLASS, obs_type="state")
    yield env
    env.close()


@pytest.mark.parametrize("seed", GOOD_SEEDS)
def test_seeded_episodes_of_the_best_class_succeed(env, seed):
    expert = GraspExpert(env)
    result = run_episode(env, expert, seed)
    assert result.success, result
    assert result.steps < 240 and result.phase in ("lift", "hold")


def test_actions_stay_in_the_action_space_and_phases_advance(env):
    expert = GraspExpert(env)
    obs, info = env.reset(seed=GOOD_SEEDS[0])
    expert.reset(GOOD_SEEDS[0])
    seen = []
    for _ in range(80):
        action = expert.act(obs, info)
        assert action.shape == env.action_space.shape and env.action_space.contains(action)
        obs, _, _, _, info = env.step(action)
        if not seen or seen[-1] != expert.phase:
            seen.append(expert.phase)
    assert seen[:3] == ["reach", "pregrasp", "approach"]  # in script order, none skipped


def _trajectory(env, expert, seed, steps=60):
    obs, info = env.reset(seed=seed)
    expert.reset(seed)
    actions, states = [], []
    for _ in range(steps):
        action = expert.act(obs, info)
        obs, _, _, _, info = env.step(action)
        actions.append(action)
        states.append(env.data.qpos.copy())
    return np.array(actions), np.array(states)


def test_same_seed_gives_the_same_episode_and_seeds_differ(env):
    expert = GraspExpert(env)
    a1, s1 = _trajectory(env, expert, 3)
    a2, s2 = _trajectory(env, GraspExpert(env), 3)
    np.testing.assert_array_equal(a1, a2)
    np.testing.assert_array_equal(s1, s2)
    a3, _ = _trajectory(env, expert, 4)
    assert not np.allclose(a1, a3)  # another seed: another object pose and expert timing


def test_closing_the_hand_10_cm_away_fails(env):
    """A deliberately wrong expert: the same script with the grasp point 10 cm to the object's right."""
    wrong = with_style(BEST_CLASS, offset=(-0.01, -0.112, 0.02), squeeze=(0.0, 0.0, 0.0))
    result = run_episode(env, GraspExpert(env, style=wrong), GOOD_SEEDS[0], max_steps=200)
    assert not result.success
    assert result.max_lift < 0.01 and result.phase in (
        "lift",
        "hold",
    )  # closed and lifting; the object stayed put


# Seeds the 50-seed benchmark (bench/experts.py) counts as successes, one per grasp of each thin class:
# the claw for an object lying across the robot's heading (turn about -80 deg), the lateral pinch for one
# lying along it (turn 3-10 deg), where the claw is out of the arm's reach.
PINCH_SEEDS = {
    ("syringe", "claw"): 1,  # object turn -76 deg
    ("syringe", "lateral"): 8,  # 3 deg
    ("surgical_instrument", "claw"): 3,  # -84 deg
    ("surgical_instrument", "lateral"): 7,  # 10 deg
}


@pytest.mark.parametrize(("object_class", "grasp"), sorted(PINCH_SEEDS))
def test_each_pinch_lifts_a_thin_object_from_the_table(object_class, grasp):
    env = GraspEnv(object_class, obs_type="state")
    try:
        expert = GraspExpert(env)
        result = run_episode(env, expert, PINCH_SEEDS[object_class, grasp])
    finally:
        env.close()
    assert (expert.episode_style is expert.style) == (grasp == "claw")
    assert result.success, result


def test_the_claw_alone_misses_an_object_lying_along_the_robot_heading():
    """Why the lateral pinch exists: the syringe of the lateral seed, grasped by the claw without its
    alternate, stays on the table (the claw's palm turn for it is out of the arm's reach)."""
    env = GraspEnv("syringe", obs_type="state")
    try:
        claw_only = with_style("syringe", alternate=None)
        result = run_episode(env, GraspExpert(env, style=claw_only), PINCH_SEEDS["syringe", "lateral"])
    finally:
        env.close()
    assert not result.success and result.max_lift < 0.01


@pytest.mark.parametrize("object_class", ["syringe", "surgical_instrument"])
@pytest.mark.parametrize("object_yaw", np.linspace(-math.pi, math.pi, 25))
def test_the_episode_grasp_is_the_claw_within_its_reach_else_the_lateral_pinch(object_class, object_yaw):
    claw = GRASP_STYLES[object_class]
    obj = mink.SE3.from_rotation_and_translation(mink.SO3.from_z_radians(object_yaw), np.zeros(3))
    chosen = style_for(claw, obj)
    low, high = claw.reach
    assert (chosen is claw) == (low <= grasp_frame_yaw(claw, obj) <= high)
    if chosen is not claw:
        assert chosen is claw.alternate and chosen.alternate is None
        # the lateral pinch heads the fingers along the object: its grasp frame is the object's turn
        assert math.remainder(grasp_frame_yaw(chosen, obj) - object_yaw, math.pi) == pytest.approx(
            0.0, abs=1e-9
        )


def test_a_class_without_an_alternate_keeps_its_style():
    style = GRASP_STYLES["bottle"]
    obj = mink.SE3.from_rotation_and_translation(mink.SO3.from_z_radians(1.0), np.zeros(3))
    assert style_for(style, obj) is style


def _object_in_palm(style, obj):
    """Where the object's grasp center (``style.center``) is in the palm frame."""
    point, palm, _ = grasp_palm_pose(style, obj)
    return palm.inverse().apply(obj.translation() + obj.rotation().apply(np.asarray(style.center)) - point)


@pytest.mark.parametrize("turn,value,palm_axis", [("roll", 0.2, 2), ("tilt", 0.5, 0)])
def test_roll_and_tilt_turn_the_palm_about_the_object(turn, value, palm_axis):
    """``roll`` lowers the thumb side (palm +z), ``tilt`` points the fingers (palm +x) down; either keeps
    the object where it was in the palm frame."""
    obj = mink.SE3.from_rotation_and_translation(mink.SO3.from_z_radians(0.3), np.array([0.35, -0.15, 0.02]))
    level = with_style("syringe", **{turn: 0.0})
    turned = with_style("syringe", **{turn: value})
    np.testing.assert_allclose(_object_in_palm(level, obj), _object_in_palm(turned, obj), atol=1e-9)
    axis = np.eye(3)[palm_axis]
    heading = [grasp_palm_pose(s, obj)[1].apply(axis) for s in (level, turned)]
    assert abs(heading[0][2]) < 1e-9 and heading[1][2] == pytest.approx(-math.sin(value))


def test_the_grasp_is_placed_about_the_center_point_of_the_object():
    """``center`` is an object-frame point: it turns with the object, whatever the grasp frame does."""
    obj = mink.SE3.from_rotation_and_translation(mink.SO3.from_z_radians(0.5), np.array([0.3, -0.1, 0.02]))
    plain = with_style("syringe", center=(0.0, 0.0, 0.0))
    shifted = with_style("syringe", center=(-0.02, 0.0, 0.0))
    moved = grasp_palm_pose(shifted, obj)[0] - grasp_palm_pose(plain, obj)[0]
    np.testing.assert_allclose(moved, obj.rotation().apply(np.array([-0.02, 0.0, 0.0])), atol=1e-12)


@pytest.mark.parametrize("object_yaw", np.linspace(-math.pi, math.pi, 13))
def test_the_grasp_frame_takes_the_symmetric_turn_nearest_the_yaw_center(object_yaw):
    style = with_style("syringe")
    obj = mink.SE3.from_rotation_and_translation(mink.SO3.from_z_radians(object_yaw), np.zeros(3))
    frame = grasp_palm_pose(style, obj)[2].as_matrix()
    yaw = math.atan2(frame[1, 0], frame[0, 0])
    assert abs(math.remainder(yaw - style.yaw_center, 2 * math.pi)) <= style.yaw_period / 2 + 1e-9
    # still a turn that fits the object: the palm's turn minus the object's is palm_yaw modulo the period
    assert math.remainder(yaw - object_yaw - style.palm_yaw, style.yaw_period) == pytest.approx(0.0, abs=1e-9)
