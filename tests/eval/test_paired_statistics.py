"""Paired comparisons of roboassist_vla.eval.statistics against hand-computed values."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from roboassist_vla.eval.statistics import mcnemar_exact, mcnemar_exact_p, paired_difference


@pytest.mark.parametrize(
    ("a_only", "b_only", "p"),
    [
        (1, 9, 22 / 1024),  # 2 · (C(10,0) + C(10,1)) / 2^10
        (0, 6, 2 / 64),  # 2 · C(6,0) / 2^6
        (2, 1, 1.0),  # 2 · (1 + 3) / 8 = 1, capped
        (0, 0, 1.0),  # no discordant pair: no evidence either way
        (3, 12, 2 * (1 + 15 + 105 + 455) / 2**15),
    ],
)
def test_mcnemar_exact_p_hand_computed(a_only: int, b_only: int, p: float) -> None:
    assert mcnemar_exact_p(a_only, b_only) == pytest.approx(p, rel=1e-12)


def test_mcnemar_counts_the_paired_table() -> None:
    a = [True, True, False, False, True, True]
    b = [True, False, True, False, False, False]
    t = mcnemar_exact(a, b)
    assert (t.a_only, t.b_only, t.both, t.neither, t.n) == (3, 1, 1, 1, 6)
    assert t.p_value == pytest.approx(2 * (1 + 4) / 16)
    with pytest.raises(ValueError, match="paired"):
        mcnemar_exact([True], [True, False])
    with pytest.raises(ValueError, match="a_only=-1"):
        mcnemar_exact_p(-1, 2)


@settings(max_examples=100, deadline=None)
@given(a_only=st.integers(0, 60), b_only=st.integers(0, 60))
def test_mcnemar_p_is_a_symmetric_probability(a_only: int, b_only: int) -> None:
    p = mcnemar_exact_p(a_only, b_only)
    assert 0.0 < p <= 1.0
    assert p == mcnemar_exact_p(b_only, a_only)
    # One more discordant pair on the side already ahead is more evidence, never less.
    if a_only > b_only:
        assert mcnemar_exact_p(a_only + 1, b_only) <= p


def test_paired_difference_known_values() -> None:
    d = paired_difference([3.0, 5.0, 7.0], [1.0, 2.0, 3.0])
    assert d.value == pytest.approx(3.0) and 2.0 <= d.low <= 3.0 <= d.high <= 4.0 and d.n == 3
    same = paired_difference([2.5] * 5, [1.0] * 5)  # a constant difference has a zero-width interval
    assert (same.value, same.low, same.high) == (1.5, 1.5, 1.5)
    empty = paired_difference([], [])
    assert empty.n == 0 and math.isnan(empty.value)
    assert paired_difference([1.0, 9.0], [0.0, 0.0], seed=3) == paired_difference(
        [1.0, 9.0], [0.0, 0.0], seed=3
    )
