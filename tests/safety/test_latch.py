"""ℓ_t = e_t ∨ (ℓ_{t−1} ∧ ¬r_ext), checked against its truth table written out row by row."""

from __future__ import annotations

import itertools

from _safety_helpers import PROPERTY
from hypothesis import given
from hypothesis import strategies as st

from roboassist_vla.safety import Latch, latch_next

# (ℓ_{t−1}, e_t, r_t) → ℓ_t, written out by hand rather than computed.
TRUTH_TABLE = {
    (False, False, False): False,
    (False, False, True): False,
    (False, True, False): True,
    (False, True, True): True,
    (True, False, False): True,
    (True, False, True): False,
    (True, True, False): True,
    (True, True, True): True,
}


def test_truth_table_rows() -> None:
    for prev, e, r in itertools.product((False, True), repeat=3):
        assert latch_next(prev, e, r) is TRUTH_TABLE[(prev, e, r)]


signals = st.lists(st.tuples(st.booleans(), st.booleans()), min_size=1, max_size=200)


@PROPERTY
@given(signals)
def test_latch_follows_truth_table_on_sequences(seq: list[tuple[bool, bool]]) -> None:
    latch, prev = Latch(), False
    assert latch.value is False
    for e, r in seq:
        now = latch.update(e, r)
        assert now is TRUTH_TABLE[(prev, e, r)]
        prev = now


@PROPERTY
@given(signals)
def test_latched_state_ends_only_on_recovery_without_anomaly(seq: list[tuple[bool, bool]]) -> None:
    latch = Latch()
    for e, r in seq:
        before = latch.value
        after = latch.update(e, r)
        if e:
            assert after  # an anomaly always latches, recovery or not
        if before and not after:
            assert r and not e  # the only way out
        if not before and after:
            assert e  # the only way in
