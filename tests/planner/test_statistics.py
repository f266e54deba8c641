"""Wilson score intervals (roboassist_vla.eval.statistics)."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from roboassist_vla.eval.statistics import percentile, summarize, wilson_interval


@pytest.mark.parametrize(
    ("k", "n", "low", "high"),
    [(13, 16, 0.5699, 0.9340), (0, 16, 0.0, 0.1936), (30, 30, 0.8865, 1.0), (6, 7, 0.4869, 0.9743)],
)
def test_wilson_reference_values(k: int, n: int, low: float, high: float) -> None:
    p = wilson_interval(k, n)
    assert p.low == pytest.approx(low, abs=1e-3) and p.high == pytest.approx(high, abs=1e-3)


@settings(max_examples=200, deadline=None)
@given(n=st.integers(1, 2000), data=st.data())
def test_wilson_contains_the_estimate_and_stays_in_unit_interval(n: int, data: st.DataObject) -> None:
    k = data.draw(st.integers(0, n))
    p = wilson_interval(k, n)
    assert 0.0 <= p.low <= k / n <= p.high <= 1.0
    assert wilson_interval(k, n, 0.99).high >= p.high - 1e-12


def test_invalid_counts_are_rejected() -> None:
    with pytest.raises(ValueError, match="successes=5, trials=4"):
        wilson_interval(5, 4)


def test_summary() -> None:
    s = summarize([1.0, 2.0, 3.0, 4.0])
    assert (s.n, s.mean, s.p95) == (4, 2.5, pytest.approx(3.85))
    assert s.sd == pytest.approx(math.sqrt(5 / 3))
    assert percentile([5.0], 95) == 5.0 and math.isnan(summarize([]).mean)
