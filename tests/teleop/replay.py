"""Replaying a recorded grasp episode in a fresh env: the teleop tests' check that a dataset is real."""

from __future__ import annotations

import numpy as np

from roboassist_vla.envs.tasks import GraspEnv


def assert_replays_to_first_success(
    object_class: str, seed: int, states: np.ndarray, actions: np.ndarray
) -> None:
    """The recorded actions, replayed from the same seed, pass through the recorded states and reach
    the grasp predicate exactly at the last frame (the recorder stops at the first success)."""
    env = GraspEnv(object_class, obs_type="state")
    try:
        obs, _ = env.reset(seed=seed)
        success = []
        for state, action in zip(states, actions, strict=True):
            np.testing.assert_allclose(obs["agent_pos"], state, atol=1e-6)
            obs, _, done, _, _ = env.step(action)
            success.append(done)
        assert success[-1] and not any(success[:-1])
    finally:
        env.close()
