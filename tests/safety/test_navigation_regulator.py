"""L1 regulator: v_cmd = 0 if d ≤ 0 else α(d)·v_nom, on the whole base command."""

from __future__ import annotations

import math

import pytest
from _safety_helpers import PROPERTY, base_velocities
from hypothesis import given
from hypothesis import strategies as st

from roboassist_vla.safety import BaseVelocity, NavigationConfig, NavigationRegulator
from roboassist_vla.safety.exceptions import InvalidCommandError

REGULATORS = [NavigationRegulator.from_config(NavigationConfig(scaling=s)) for s in ("linear", "ssm")]


@PROPERTY
@given(st.sampled_from(REGULATORS), base_velocities(), st.floats(-3.0, 5.0))
def test_paper_equation(reg: NavigationRegulator, v: BaseVelocity, d: float) -> None:
    out = reg.regulate(v, d)
    if d <= 0:
        assert out.command.is_zero() and out.alpha == 0.0
    else:
        assert out.command == v.scaled(reg.scaling(d)) and out.alpha == reg.scaling(d)
    assert out.command.planar_speed <= v.planar_speed + 1e-12  # L1 never speeds up
    assert abs(out.command.yaw_rate) <= abs(v.yaw_rate)


def test_reasons_and_unknown_clearance() -> None:
    reg = REGULATORS[0]
    v = BaseVelocity(0.3, 0.1, 0.2)
    assert reg.regulate(v, 5.0).command == v and reg.regulate(v, 5.0).reason == ""
    assert "stop at Ω_op" in reg.regulate(v, 0.0).reason
    nan = reg.regulate(v, math.nan)
    assert nan.command.is_zero() and "NaN" in nan.reason
    assert reg.regulate(v, 0.525).alpha == pytest.approx(0.5)  # halfway on the 0.05-1.0 m ramp


def test_speed_above_certified_maximum_is_rejected() -> None:
    with pytest.raises(InvalidCommandError, match="max_speed_mps"):
        REGULATORS[1].regulate(BaseVelocity(0.4, 0.4, 0.0), 5.0)  # ‖v‖ = 0.57 m/s > 0.5 m/s
