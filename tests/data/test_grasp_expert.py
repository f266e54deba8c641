"""The scripted grasp expert drives GraspEnv through its action space, in real physics."""

import numpy as np
import pytest

from roboassist_vla.data.experts import GraspExpert, run_episode
from roboassist_vla.data.experts.grasp import with_style
from roboassist_vla.envs.tasks import GraspEnv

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
