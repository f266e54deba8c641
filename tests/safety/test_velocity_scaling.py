"""α(d) of both families: in [0, 1], 0 at d ≤ 0, monotone non-decreasing, 1 far away."""

from __future__ import annotations

import itertools
import math

import pytest
from _safety_helpers import PROPERTY
from hypothesis import given
from hypothesis import strategies as st

from roboassist_vla.safety import (
    LinearRampScaling,
    NavigationConfig,
    SpeedSeparationScaling,
    make_velocity_scaling,
)
from roboassist_vla.safety.exceptions import InvalidConfigError
from roboassist_vla.safety.velocity_scaling import VelocityScaling

nonneg = st.floats(0.0, 2.0)


@st.composite
def scalings(draw: st.DrawFn) -> VelocityScaling:
    if draw(st.booleans()):
        d_stop = draw(st.floats(0.0, 1.0))
        return LinearRampScaling(d_stop, d_stop + draw(st.floats(0.01, 2.0)))
    return SpeedSeparationScaling(
        human_speed_mps=draw(nonneg),
        reaction_time_s=draw(st.floats(0.0, 0.5)),
        robot_decel_mps2=draw(st.floats(0.1, 5.0)),
        intrusion_m=draw(st.floats(0.0, 0.5)),
        position_uncertainty_m=draw(st.floats(0.0, 0.2)),
        max_speed_mps=draw(st.floats(0.05, 1.5)),
    )


distances = st.floats(-5.0, 10.0, allow_nan=False)


@PROPERTY
@given(scalings(), st.lists(distances, min_size=2, max_size=50))
def test_alpha_in_unit_interval_and_monotone(scaling: VelocityScaling, ds: list[float]) -> None:
    ds = sorted(ds)
    alphas = [scaling(d) for d in ds]
    assert all(0.0 <= a <= 1.0 for a in alphas)
    assert all(a0 <= a1 for a0, a1 in itertools.pairwise(alphas))


@PROPERTY
@given(scalings(), st.floats(-100.0, 0.0))
def test_alpha_zero_at_or_inside_boundary(scaling: VelocityScaling, d: float) -> None:
    assert scaling(d) == 0.0
    assert scaling(math.nan) == 0.0  # unknown clearance counts as contact


@PROPERTY
@given(scalings(), st.floats(0.0, 100.0))
def test_alpha_one_far_away(scaling: VelocityScaling, extra: float) -> None:
    d_full = scaling.full_speed_distance()
    assert scaling(d_full) == 1.0  # exactly, at the full-speed distance itself
    assert scaling(d_full + extra) == 1.0
    assert scaling(math.inf) == 1.0
    assert scaling(math.nextafter(d_full, 0.0)) <= 1.0


def test_linear_ramp_values() -> None:
    ramp = LinearRampScaling(0.1, 1.1)
    assert ramp(0.1) == 0.0
    assert ramp(0.6) == pytest.approx(0.5)
    assert ramp(1.1) == 1.0


def test_ssm_allowed_speed_stops_before_protective_distance() -> None:
    ssm = SpeedSeparationScaling(1.6, 0.1, 1.0, 0.0, 0.05, 0.5)
    for d in (0.3, 0.6, 1.0):
        v = ssm.allowed_speed(d)
        assert ssm.protective_distance(v) == pytest.approx(d)  # the root is exact: S_p(v_allow) = d
    assert ssm.allowed_speed(0.21 - 1e-9) == 0.0  # v_h·T_r + Z = 0.21 m: even standing is too close
    assert ssm.full_speed_distance() == pytest.approx(0.125 + 0.85 + 0.16 + 0.05)


def test_factory_and_validation() -> None:
    assert isinstance(make_velocity_scaling(NavigationConfig(scaling="linear")), LinearRampScaling)
    assert isinstance(make_velocity_scaling(NavigationConfig(scaling="ssm")), SpeedSeparationScaling)
    with pytest.raises(InvalidConfigError, match="d_slow_m"):
        LinearRampScaling(0.5, 0.5)
