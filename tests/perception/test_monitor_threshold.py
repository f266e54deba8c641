"""The learned monitor's calibration rule and its one-number baseline, on tiny synthetic scores."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from roboassist_vla.perception.interaction_classifier.training import (
    FrameSplit,
    choose_threshold,
    metrics,
    pixel_change,
)
from roboassist_vla.runtime.hazards import HAZARDS, TRAINING_MOTIONS, draw_hazard


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.tuples(st.booleans(), st.floats(0.0, 1.0)), min_size=2, max_size=200),
    st.sampled_from([0.0, 0.02, 0.1]),
)
def test_threshold_keeps_the_false_alarm_budget_when_one_can(pairs, budget) -> None:
    labels = np.array([p[0] for p in pairs])
    score = np.array([p[1] for p in pairs])
    t = choose_threshold(labels, score, budget)
    m = metrics(labels, score >= t)
    if (~labels).any() and (score[~labels] < 0.99).all():  # the grid's top keeps every safe frame safe
        assert m.false_alarm_rate <= budget + 1e-12


def test_threshold_prefers_recall_within_the_budget() -> None:
    labels = np.array([0] * 98 + [1, 1], dtype=bool)
    score = np.r_[np.linspace(0.0, 0.5, 98), 0.6, 0.9]
    t = choose_threshold(labels, score, 0.02)
    assert 0.5 < t <= 0.6  # both risks caught, no false alarm


def test_pixel_change_is_the_mean_absolute_change_of_the_wrist_view() -> None:
    images = np.zeros((3, 2, 4, 4, 3), np.uint8)
    images[1, 1] = 10  # the wrist view brightens by 10 on tick 1
    images[2, 0] = 200  # only the global view changes on tick 2
    split = FrameSplit(images, np.zeros(3, np.int64), np.zeros(3), np.arange(3), ("global", "right_wrist"))
    np.testing.assert_allclose(pixel_change(split), [0.0, 10.0, 10.0])


def test_benchmark_hazards_are_a_subset_of_the_training_motions() -> None:
    assert set(HAZARDS) < set(TRAINING_MOTIONS)
    rng = np.random.default_rng(0)
    for kind in TRAINING_MOTIONS[:-1]:
        drawn = draw_hazard(kind, rng, returns=True)
        assert len(drawn["dart"]) == 3 and any(drawn["dart"]) and drawn["dart_speed_mps"] > 0


def test_two_lag_encoding_appends_the_change_over_two_ticks() -> None:
    from roboassist_vla.perception.interaction_classifier.model import encode

    rng = np.random.default_rng(1)
    now, before, earlier = (rng.integers(0, 256, (2, 4, 4, 3), dtype=np.uint8) for _ in range(3))
    one = encode(now, before, pool=2)
    two = encode(now, before, pool=2, earlier=earlier)
    assert one.shape == (6, 2, 2) and two.shape == (12, 2, 2)
    np.testing.assert_allclose(two[:6], one)
    np.testing.assert_allclose(two[6:], encode(now, earlier, pool=2), rtol=1e-6)
