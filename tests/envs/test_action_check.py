"""The env's action check runs before anything touches the action: size from the layout, finite entries."""

import math

import numpy as np
import pytest

from roboassist_vla.sim.exceptions import ConfigError


def _hold(env) -> np.ndarray:
    obs, _ = env.reset(seed=0)
    return np.concatenate([obs["agent_pos"][:7], np.zeros(6)])


@pytest.mark.parametrize("size", [0, 1, 12, 14, 26])
def test_wrong_size_is_refused_with_the_layout_size(grasp_env, size: int) -> None:
    _hold(grasp_env)
    time_before = grasp_env.time
    with pytest.raises(ConfigError, match=rf"^action\.shape=\({size},\): expected 13 values \(right_") as err:
        grasp_env.step(np.full(size, 0.1))
    assert "\n" not in str(err.value)
    assert grasp_env.time == time_before  # nothing was simulated


def test_non_finite_entry_is_refused_naming_its_joint(grasp_env) -> None:
    action = _hold(grasp_env)
    action[8] = math.nan
    with pytest.raises(ConfigError, match=r"^action\[8\] \(right_hand_thumb_flex\)=nan: expected a finite"):
        grasp_env.step(action)
    action[8] = math.inf
    with pytest.raises(ConfigError, match=r"action\[8\]"):
        grasp_env.step(action)


def test_non_numeric_action_is_refused(grasp_env) -> None:
    _hold(grasp_env)
    for bad in ("open", [[0.1] * 7, [0.2] * 6], None):
        with pytest.raises(ConfigError, match=r"^action"):
            grasp_env.step(bad)


def test_a_batch_of_one_is_the_action(grasp_env) -> None:
    action = _hold(grasp_env)
    grasp_env.step(action[None, :])  # (1, 13), as a policy's batched output
    assert grasp_env.time > 0.0
