"""Detector unit tests with synthetic signals at, just below and just above each threshold and persistence."""

from __future__ import annotations

import math

import numpy as np
import pytest

from roboassist_vla.safety.detectors import ForceDetector, JointVelocityDetector, OscillationDetector
from roboassist_vla.safety.exceptions import InvalidConfigError, InvalidSignalError

LIMIT, TRANSIENT, P = 140.0, 280.0, 3
EPS = 1e-6


def _force() -> ForceDetector:
    return ForceDetector(np.array([LIMIT, 150.0]), np.array([TRANSIENT, 300.0]), P)


def _run(detector, samples: list[np.ndarray]) -> list[bool]:
    return [detector.update(s) for s in samples]


@pytest.mark.parametrize(
    ("value", "ticks", "expected_last"),
    [
        (LIMIT - EPS, P, False),  # just below, held for the persistence: never
        (LIMIT, P, False),  # at the threshold: not "over"
        (LIMIT + EPS, P - 1, False),  # just above, one tick short of the persistence
        (LIMIT + EPS, P, True),  # just above, exactly the persistence
        (LIMIT + EPS, P + 5, True),
    ],
)
def test_force_threshold_and_persistence(value: float, ticks: int, expected_last: bool) -> None:
    flags = _run(_force(), [np.array([value, 0.0])] * ticks)
    assert flags[-1] is expected_last
    assert not any(flags[:-1]) or expected_last  # it cannot fire before the persistence is reached
    if expected_last:
        assert flags.index(True) == P - 1


def test_force_persistence_counts_over_the_window() -> None:
    # P = 3: the condition now and on 3 of the last 5 ticks; a dip does not restart the count.
    over, dip = np.array([LIMIT + 1.0, 0.0]), np.array([LIMIT, 0.0])
    assert _run(_force(), [over, over, dip, over]) == [False, False, False, True]
    assert _run(_force(), [over, dip, dip, over, dip, dip, over]) == [False] * 7  # 2 of any 5
    assert _run(_force(), [over, dip, over, dip, over]) == [False] * 4 + [True]  # every other tick


@pytest.mark.parametrize(
    ("value", "fires"), [(TRANSIENT - EPS, False), (TRANSIENT, False), (TRANSIENT + EPS, True)]
)
def test_force_transient_limit_trips_in_one_tick(value: float, fires: bool) -> None:
    detector = _force()
    assert detector.update(np.array([value, 0.0])) is fires
    if fires:
        assert detector.offenders.tolist() == [0]


def test_force_uses_per_link_limits_and_magnitude() -> None:
    detector = ForceDetector(np.array([LIMIT, 150.0]), np.array([TRANSIENT, 300.0]), 1)
    assert detector.update(np.array([0.0, 145.0])) is False  # above the hand limit, below the arm limit
    assert detector.update(np.array([0.0, -150.0 - EPS])) is True  # a signed reading counts by magnitude
    assert detector.offenders.tolist() == [1]


def test_force_nan_trips_immediately() -> None:
    assert _force().update(np.array([math.nan, 0.0])) is True


@pytest.mark.parametrize(
    ("scale", "ticks", "persistence", "fires"),
    [
        (1 - 1e-9, 3, 1, False),
        (1.0, 3, 1, False),
        (1 + 1e-9, 1, 1, True),
        (1 + 1e-9, 1, 2, False),
        (1 + 1e-9, 2, 2, True),
    ],
)
def test_joint_velocity_threshold(scale: float, ticks: int, persistence: int, fires: bool) -> None:
    limits = np.array([2.0, 3.0])
    detector = JointVelocityDetector(limits, persistence)
    flags = _run(detector, [np.array([0.0, -3.0 * scale])] * ticks)  # negative direction counts too
    assert flags[-1] is fires
    if fires:
        assert detector.offenders.tolist() == [1]


def test_joint_velocity_nan_trips() -> None:
    assert JointVelocityDetector(np.array([1.0]), 1).update(np.array([math.nan])) is True


AMP, WINDOW, CHANGES = 0.5, 10, 4


def _osc() -> OscillationDetector:
    return OscillationDetector(2, WINDOW, CHANGES, AMP)


def _alternating(value: float, n: int) -> list[np.ndarray]:
    return [np.array([value * (-1) ** i, 0.0]) for i in range(n)]


@pytest.mark.parametrize(
    ("value", "n_samples", "fires"),
    [
        (AMP + EPS, CHANGES + 1, True),  # n changes need n + 1 samples
        (AMP + EPS, CHANGES, False),  # one change short
        (AMP, 30, False),  # at the amplitude: inside the dead band
        (AMP - EPS, 30, False),
    ],
)
def test_oscillation_amplitude_and_count(value: float, n_samples: int, fires: bool) -> None:
    assert _run(_osc(), _alternating(value, n_samples))[-1] is fires


def test_oscillation_window_edge() -> None:
    # A reversal every 3 ticks (changes at ticks 3, 6, 9, 12, ...): 4 changes span 10 ticks.
    period3 = [np.array([v, 0.0]) for v in ([1.0, 0.0, 0.0, -1.0, 0.0, 0.0] * 5)]
    assert not any(_run(OscillationDetector(2, 9, 4, AMP), period3))  # window one tick too short
    flags = _run(OscillationDetector(2, 10, 4, AMP), period3)
    assert flags.index(True) == 12  # the window [3, 12] holds the changes at 3, 6, 9, 12


def test_oscillation_window_slides_out() -> None:
    detector = _osc()
    flags = _run(detector, _alternating(1.0, CHANGES + 1) + [np.zeros(2)] * (WINDOW - 1))
    assert flags[CHANGES] is True
    assert flags[-1] is False  # the first change left the window
    assert flags.index(False, CHANGES) == WINDOW + 1  # the first change (tick 1) leaves at tick 1 + WINDOW


def test_oscillation_ignores_dead_band_between_reversals() -> None:
    # Reversal through the dead band counts once; noise inside the band never counts.
    samples = [np.array([v, 0.0]) for v in (1.0, 0.1, -0.1, 0.2, -1.0, 0.0, 1.0, 0.3, -1.0, 0.4, 1.0)]
    flags = _run(_osc(), samples)
    assert flags[-1] is True and not any(flags[:-1])


def test_oscillation_needs_same_joint() -> None:
    # Two joints, two changes each: no single joint reaches the count.
    samples = [
        np.array([1.0, 0.0]),
        np.array([-1.0, 0.0]),
        np.array([1.0, 1.0]),
        np.array([1.0, -1.0]),
        np.array([1.0, 1.0]),
    ]
    assert not any(_run(_osc(), samples))


def test_reset_and_validation() -> None:
    detector = _osc()
    _run(detector, _alternating(1.0, CHANGES + 1))
    detector.reset()
    assert detector.update(np.zeros(2)) is False
    with pytest.raises(InvalidSignalError, match="joint_velocities"):
        detector.update(np.zeros(3))
    with pytest.raises(InvalidConfigError, match="limits_n"):
        ForceDetector(np.array([-1.0]), np.array([1.0]), 1)
    with pytest.raises(InvalidConfigError, match="transient_n"):
        ForceDetector(np.array([10.0]), np.array([5.0]), 1)
    with pytest.raises(InvalidConfigError, match="ticks"):
        JointVelocityDetector(np.array([1.0]), 0)
