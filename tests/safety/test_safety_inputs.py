"""Bad and intermittent safety inputs: a broken sensor latches for every persistence, constructors
refuse what ``from_config`` refuses, the clearance is a finite float or the safety error, and
α is exactly 1 from the full-speed distance on."""

from __future__ import annotations

import math

import numpy as np
import pytest
from _safety_helpers import LINK_REGIONS, N_JOINTS, PROPERTY, QD_LIMITS, base_velocities, proprio
from hypothesis import given
from hypothesis import strategies as st
from test_velocity_scaling import scalings

from roboassist_vla.safety import (
    BaseVelocity,
    Disc,
    NavigationConfig,
    NavigationRegulator,
    ProtectedRegion,
    RuntimeSupervisor,
    SupervisorConfig,
    make_velocity_scaling,
)
from roboassist_vla.safety.detectors import JointVelocityDetector
from roboassist_vla.safety.exceptions import InvalidConfigError, InvalidSignalError
from roboassist_vla.safety.velocity_scaling import VelocityScaling

persistences = st.integers(1, 12)


@st.composite
def intermittent(draw: st.DrawFn, n_ticks: int = 40) -> list[bool]:
    """Which ticks carry the fault: any pattern with at least one faulty tick."""
    pattern = draw(st.lists(st.booleans(), min_size=1, max_size=n_ticks))
    pattern[draw(st.integers(0, len(pattern) - 1))] = True
    return pattern


@PROPERTY
@given(persistences, persistences, intermittent(), st.sampled_from([math.nan, math.inf, -math.inf]))
def test_intermittent_non_finite_joint_velocity_latches(
    p_velocity: int, p_force: int, faulty: list[bool], bad: float
) -> None:
    supervisor = RuntimeSupervisor(
        SupervisorConfig(joint_velocity_persistence_ticks=p_velocity, force_persistence_ticks=p_force),
        QD_LIMITS,
        LINK_REGIONS,
    )
    first = faulty.index(True)
    for t, fault in enumerate(faulty):
        qd = [0.1] * N_JOINTS
        if fault:
            qd[t % N_JOINTS] = bad
        status = supervisor.step(proprio(t * 0.02, qd, [0.0] * len(LINK_REGIONS)))
        assert status.latched is (t >= first)  # in the tick the bad reading arrives, and then stays
        if fault:
            assert status.e_velocity


@PROPERTY
@given(persistences, intermittent(), st.sampled_from([math.nan, math.inf]))
def test_intermittent_non_finite_force_latches(persistence: int, faulty: list[bool], bad: float) -> None:
    supervisor = RuntimeSupervisor(
        SupervisorConfig(force_persistence_ticks=persistence), QD_LIMITS, LINK_REGIONS
    )
    first = faulty.index(True)
    for t, fault in enumerate(faulty):
        forces = [bad if fault else 10.0] + [0.0] * (len(LINK_REGIONS) - 1)
        assert supervisor.step(proprio(t * 0.02, [0.0] * N_JOINTS, forces)).latched is (t >= first)


@PROPERTY
@given(persistences, st.integers(0, 1), st.floats(1.0 + 1e-9, 10.0))
def test_over_limit_every_other_tick_trips_within_the_window(
    persistence: int, phase: int, scale: float
) -> None:
    # A finite over-limit reading on every other tick: p of any 2p − 1 ticks, so it must trip.
    detector = JointVelocityDetector(QD_LIMITS, persistence)
    flags = [
        detector.update(QD_LIMITS * (scale if (t + phase) % 2 == 0 else 0.5)) for t in range(4 * persistence)
    ]
    first_over = phase % 2
    assert True in flags
    assert flags.index(True) == first_over + 2 * (persistence - 1)


@PROPERTY
@given(persistences, st.integers(1, 30))
def test_steady_fault_trips_on_its_persistence_tick(persistence: int, extra: int) -> None:
    detector = JointVelocityDetector(QD_LIMITS, persistence)
    flags = [detector.update(QD_LIMITS * 1.5) for _ in range(persistence + extra)]
    assert flags.index(True) == persistence - 1 and all(flags[persistence - 1 :])


bad_speeds = st.sampled_from([math.nan, math.inf, -math.inf, 0.0, -0.5, True, "0.5", None])


@PROPERTY
@given(st.sampled_from(["linear", "ssm"]), bad_speeds)
def test_regulator_constructor_refuses_what_from_config_refuses(family: str, speed: object) -> None:
    with pytest.raises(InvalidConfigError, match="max_speed_mps"):
        NavigationConfig(scaling=family, max_speed_mps=speed)  # type: ignore[arg-type]
    scaling = make_velocity_scaling(NavigationConfig(scaling=family))
    with pytest.raises(InvalidConfigError, match=r"NavigationRegulator\.max_speed_mps"):
        NavigationRegulator(scaling, speed)  # type: ignore[arg-type]


@PROPERTY
@given(st.floats(allow_nan=True, allow_infinity=True))
def test_regulator_constructor_agrees_with_from_config(speed: float) -> None:
    try:
        cfg = NavigationConfig(max_speed_mps=speed)
    except InvalidConfigError:
        with pytest.raises(InvalidConfigError):
            NavigationRegulator(make_velocity_scaling(NavigationConfig()), speed)
    else:
        direct = NavigationRegulator(make_velocity_scaling(cfg), speed)
        assert direct.max_speed_mps == NavigationRegulator.from_config(cfg).max_speed_mps


def test_regulator_constructor_checks_scaling_and_ssm_speed() -> None:
    with pytest.raises(InvalidConfigError, match=r"NavigationRegulator\.scaling"):
        NavigationRegulator(lambda d: 1.0, 0.5)  # type: ignore[arg-type]
    ssm = make_velocity_scaling(NavigationConfig(scaling="ssm", max_speed_mps=0.5))
    with pytest.raises(InvalidConfigError, match="SSM v_max"):
        NavigationRegulator(ssm, 0.8)  # α = 1 certifies only 0.5 m/s
    assert NavigationRegulator(ssm, 0.4).max_speed_mps == 0.4


REGULATOR = NavigationRegulator.from_config(NavigationConfig())
not_floats = st.one_of(
    st.text(max_size=5),
    st.none(),
    st.booleans(),
    st.lists(st.floats(), max_size=2),
    st.complex_numbers(),
    st.sampled_from([math.inf, -math.inf, np.float64(math.inf)]),
)


@PROPERTY
@given(base_velocities(), not_floats)
def test_clearance_other_than_a_finite_float_is_the_safety_error(v: BaseVelocity, d: object) -> None:
    with pytest.raises(InvalidSignalError, match="clearance_m"):
        REGULATOR.regulate(v, d)  # type: ignore[arg-type]


@PROPERTY
@given(base_velocities(), st.floats(allow_infinity=False) | st.integers(-10, 10).map(np.float32))
def test_finite_or_nan_clearance_is_regulated(v: BaseVelocity, d: float) -> None:
    out = REGULATOR.regulate(v, d)
    assert 0.0 <= out.alpha <= 1.0
    assert isinstance(out.clearance_m, float)
    if not d > 0:
        assert out.command.is_zero()


def test_region_clearance_of_a_non_numeric_reference_is_the_safety_error() -> None:
    region = ProtectedRegion((Disc(np.zeros(2), 1.0),))
    for bad in ("ab", ["x", 1.0], {"x": 1}, [[1.0, 2.0], [3.0]]):
        with pytest.raises(InvalidSignalError, match="reference_xy"):
            region.clearance(bad)  # type: ignore[arg-type]


@PROPERTY
@given(scalings(), st.floats(0.0, 1e6))
def test_alpha_exactly_one_from_the_full_speed_distance(scaling: VelocityScaling, extra: float) -> None:
    d_full = scaling.full_speed_distance()
    assert scaling(d_full) == 1.0
    assert scaling(d_full + extra) == 1.0
    v_max = getattr(scaling, "v_max", 0.5)
    regulator = NavigationRegulator(scaling, v_max)
    v = BaseVelocity(v_max, 0.0, 0.2)
    assert regulator.regulate(v, d_full).command == v  # full speed: the nominal command itself
