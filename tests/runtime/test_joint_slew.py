"""The arm joint target slew limit of the deployment's manipulation skills."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from roboassist_vla.runtime.joint_slew import JointSlewLimit

ARMS = np.array([0, 1, 2, 3, 4, 5, 6, 13, 14, 15, 16, 17, 18, 19])
DT = 1.0 / 30.0
actions = arrays(np.float64, 29, elements=st.floats(-3.0, 3.0, allow_nan=False))


@settings(max_examples=200, deadline=None)
@given(actions, st.lists(actions, min_size=1, max_size=8))
def test_arm_targets_move_at_most_the_limit_and_nothing_else_is_touched(start, sequence):
    slew = JointSlewLimit(ARMS, DT, max_speed=3.0)
    slew.start(start)
    previous = start[ARMS]
    others = np.setdiff1d(np.arange(29), ARMS)
    for action in sequence:
        out = slew(action)
        assert np.all(np.abs(out[ARMS] - previous) <= 3.0 * DT + 1e-12)
        np.testing.assert_array_equal(out[others], action[others])  # hands and base as sent
        # A target within reach is sent exactly; one beyond it is approached along its own sign.
        reachable = np.abs(action[ARMS] - previous) <= 3.0 * DT
        np.testing.assert_allclose(out[ARMS][reachable], action[ARMS][reachable], rtol=0, atol=1e-12)
        assert np.all(np.sign(out[ARMS] - previous) * np.sign(action[ARMS] - previous) >= 0)
        previous = out[ARMS]


def test_a_jump_is_spread_over_control_periods():
    slew = JointSlewLimit(ARMS, DT, max_speed=3.0)
    slew.start(np.zeros(29))
    target = np.zeros(29)
    target[2] = 1.0  # 1 rad at once: 10 periods at 0.1 rad
    sent = [slew(target)[2] for _ in range(12)]
    np.testing.assert_allclose(sent[:10], np.arange(1, 11) * 0.1)
    assert sent[10] == sent[11] == 1.0


@pytest.mark.parametrize(("speed", "dt"), [(0.0, DT), (3.0, 0.0), (-1.0, DT)])
def test_a_bad_limit_is_refused(speed, dt):
    with pytest.raises(ValueError, match="joint slew limit"):
        JointSlewLimit(ARMS, dt, max_speed=speed)
