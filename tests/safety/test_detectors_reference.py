"""The detectors' vectorised fast paths against a literal, per-channel reading of their definitions.

The detectors skip work on quiet ticks (no channel above its limit, fewer sign changes in the window
than the count); these properties check, on random sequences mixing values at, just below and just
above each threshold, NaN and ±inf, that every tick's flag and offenders equal those of the plain
loops below, which restate the module docstring of ``safety/detectors.py`` one channel at a time.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np
import pytest
from _safety_helpers import PROPERTY
from hypothesis import given
from hypothesis import strategies as st

from roboassist_vla.safety.detectors import ForceDetector, JointVelocityDetector, OscillationDetector

LIMITS = (2.0, 3.0, 140.0)
TRANSIENTS = (4.0, 3.0, 280.0)  # the middle channel: transient limit equal to the limit
AMPLITUDE, WINDOW, MIN_CHANGES = 0.5, 6, 3


def _around(thresholds: tuple[float, ...]) -> st.SearchStrategy[float]:
    near = [x for t in thresholds for x in (t, math.nextafter(t, 0.0), math.nextafter(t, math.inf))]
    special = [0.0, math.nan, math.inf, -math.inf]
    values = st.sampled_from(near + [-x for x in near] + special)
    return values | st.floats(-2 * max(thresholds), 2 * max(thresholds))


def _sequences(n: int, thresholds: tuple[float, ...]) -> st.SearchStrategy[list[list[float]]]:
    tick = st.lists(_around(thresholds), min_size=n, max_size=n)
    # Long quiet stretches matter: they are what the fast paths skip.
    quiet = st.just([0.0] * n)
    return st.lists(tick | quiet, min_size=1, max_size=40)


def _above(x: float, limit: float) -> bool:
    return not abs(x) <= limit  # NaN is above every limit


def reference_exceedance(
    sequence: list[list[float]], limits: tuple[float, ...], ticks: int, transient: tuple[float, ...] | None
) -> list[list[int]]:
    """Offenders per tick: above the limit now and on >= ``ticks`` of the last 2·ticks − 1 ticks,
    non-finite now, or above the transient limit now."""
    history: list[deque[bool]] = [deque(maxlen=2 * ticks - 1) for _ in limits]
    out = []
    for values in sequence:
        offenders = []
        for i, x in enumerate(values):
            above = _above(x, limits[i])
            history[i].append(above)
            persistent = above and sum(history[i]) >= ticks
            if persistent or not math.isfinite(x) or (transient is not None and _above(x, transient[i])):
                offenders.append(i)
        out.append(offenders)
    return out


def reference_oscillation(sequence: list[list[float]]) -> list[list[int]]:
    """Offenders per tick: >= MIN_CHANGES sign changes of significant samples in the last WINDOW ticks."""
    n = len(sequence[0])
    last = [0.0] * n
    events: list[deque[bool]] = [deque(maxlen=WINDOW) for _ in range(n)]
    out = []
    for values in sequence:
        for j, v in enumerate(values):
            significant = abs(v) > AMPLITUDE  # False for NaN
            events[j].append(significant and v * last[j] < 0)
            if significant:
                last[j] = v
        out.append([j for j in range(n) if sum(events[j]) >= MIN_CHANGES])
    return out


def _flags_and_offenders(detector, sequence: list[list[float]]) -> list[list[int]]:
    out = []
    for values in sequence:
        flag = detector.update(np.array(values))
        assert flag is bool(detector.offenders.size)
        out.append(detector.offenders.tolist())
    return out


@PROPERTY
@given(_sequences(len(LIMITS), LIMITS + TRANSIENTS), st.integers(1, 4))
def test_force_detector_equals_its_definition(sequence: list[list[float]], persistence: int) -> None:
    detector = ForceDetector(np.array(LIMITS), np.array(TRANSIENTS), persistence)
    assert _flags_and_offenders(detector, sequence) == reference_exceedance(
        sequence, LIMITS, persistence, TRANSIENTS
    )


@PROPERTY
@given(_sequences(len(LIMITS), LIMITS), st.integers(1, 4))
def test_joint_velocity_detector_equals_its_definition(sequence: list[list[float]], persistence: int) -> None:
    detector = JointVelocityDetector(np.array(LIMITS), persistence)
    assert _flags_and_offenders(detector, sequence) == reference_exceedance(
        sequence, LIMITS, persistence, None
    )


# ±inf × 0 (a first significant inf sample) is NaN with numpy's warning; NaN is never a change.
INF_TIMES_ZERO = pytest.mark.filterwarnings("ignore:invalid value encountered in multiply")


@INF_TIMES_ZERO
@PROPERTY
@given(_sequences(3, (AMPLITUDE, 1.0)))
def test_oscillation_detector_equals_its_definition(sequence: list[list[float]]) -> None:
    detector = OscillationDetector(3, WINDOW, MIN_CHANGES, AMPLITUDE)
    assert _flags_and_offenders(detector, sequence) == reference_oscillation(sequence)


@INF_TIMES_ZERO
@PROPERTY
@given(_sequences(3, (AMPLITUDE, 1.0)), st.integers(0, 40))
def test_reset_equals_a_new_detector(sequence: list[list[float]], cut: int) -> None:
    used = OscillationDetector(3, WINDOW, MIN_CHANGES, AMPLITUDE)
    force = ForceDetector(np.array(LIMITS), np.array(TRANSIENTS), 2)
    _flags_and_offenders(used, sequence[:cut])
    _flags_and_offenders(force, [[140.5] * 3] * (cut % 3))
    used.reset()
    force.reset()
    assert _flags_and_offenders(used, sequence) == reference_oscillation(sequence)
    assert _flags_and_offenders(force, sequence) == reference_exceedance(sequence, LIMITS, 2, TRANSIENTS)
