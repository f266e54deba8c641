"""The handover expert's reading of the surgeon's palm: offered only when held level, still and watched."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from roboassist_vla.data.experts.palm_tracker import PalmOffer, PalmTracker

UP = np.array([0.0, 0.0, 1.0])
DT = 1.0 / 30.0


def _feed(tracker: PalmTracker, positions, t0: float = 0.0, normal=UP, in_zone=True, dt=DT) -> float:
    t = t0
    for p in positions:
        tracker.update(t, np.asarray(p, dtype=float), normal, in_zone)
        t += dt
    return t


def test_a_still_level_palm_is_offered_once_watched_long_enough():
    tracker = PalmTracker()
    still = [(0.5, 0.2, 1.1)] * 6  # 5 intervals = 0.167 s of stillness: not yet
    _feed(tracker, still)
    assert not tracker.offered and not tracker.withdrawn
    _feed(tracker, still[:2], t0=6 * DT)
    assert tracker.offered and tracker.last_offered is not None


def test_motion_tilt_zone_and_gaps_each_take_the_offer_away():
    offer = PalmOffer()
    still = [(0.5, 0.2, 1.1)] * 10
    tracker = PalmTracker(offer)
    t = _feed(tracker, still)
    assert tracker.offered
    tracker.update(t, np.array([0.5, 0.2 + 0.2 * DT, 1.1]), UP, True)  # 0.2 m/s: moving
    assert not tracker.offered and tracker.withdrawn
    tracker.reset()
    _feed(tracker, still, normal=np.array([math.sin(0.6), 0.0, math.cos(0.6)]))  # tilted 0.6 rad
    assert not tracker.offered and tracker.withdrawn
    tracker.reset()
    _feed(tracker, still, in_zone=False)
    assert not tracker.offered and tracker.withdrawn
    tracker.reset()
    t = _feed(tracker, still)
    tracker.update(t + 1.0, np.array(still[0]), UP, True)  # not watched for 1 s: vouch for nothing
    assert not tracker.offered and not tracker.withdrawn and math.isinf(tracker.speed_mps)


readings = st.lists(
    st.tuples(
        st.floats(0.0, 0.2),  # time step, s (gaps included)
        st.floats(-0.02, 0.02),  # displacement per axis, m
        st.floats(0.0, 1.2),  # tilt, rad
        st.booleans(),  # in zone
    ),
    min_size=1,
    max_size=40,
)


@settings(max_examples=200, deadline=None)
@given(readings)
def test_an_offered_palm_was_still_level_in_zone_and_watched_without_a_gap(seq):
    offer = PalmOffer()
    tracker = PalmTracker(offer)
    t, p = 0.0, np.array([0.5, 0.2, 1.1])
    history: list[tuple[float, np.ndarray, float, bool]] = []
    for dt, dp, tilt, zone in seq:
        t, p = t + dt, p + dp
        normal = np.array([math.sin(tilt), 0.0, math.cos(tilt)])
        tracker.update(t, p, normal, zone)
        if dt > 0.0 or not history:
            history.append((t, p.copy(), tilt, zone))
        if not tracker.offered:
            continue
        assert not tracker.withdrawn  # the withdrawal thresholds are looser than the offer's
        assert zone and tilt <= offer.max_tilt_rad + 1e-9
        # The still run covers the last still_for_s: from the latest reading at or before its start on,
        # every reading came at most max_gap_s after the one before and moved slower than still_speed_mps.
        start = max(k for k, h in enumerate(history) if h[0] <= t - offer.still_for_s + 1e-12)
        for (t0, p0, _, _), (t1, p1, _, _) in zip(history[start:-1], history[start + 1 :], strict=True):
            assert 0.0 < t1 - t0 <= offer.max_gap_s
            assert np.linalg.norm(p1 - p0) / (t1 - t0) < offer.still_speed_mps


def test_same_readings_same_answers():
    rng = np.random.default_rng(3)
    steps = np.array([0.5, 0.2, 1.1]) + rng.uniform(-0.003, 0.003, (50, 3)).cumsum(axis=0)
    a, b = PalmTracker(), PalmTracker()
    out = []
    for tracker in (a, b):
        t, seen = 0.0, []
        for p in steps:
            tracker.update(t, p, UP, True)
            seen.append((tracker.offered, tracker.withdrawn, tracker.speed_mps))
            t += DT
        out.append(seen)
    assert out[0] == out[1]
