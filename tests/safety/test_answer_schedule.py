"""When an asynchronous L2 answer reaches the loop: the deadline always wins, and in simulated time
the physical arrival of the answer changes nothing."""

from __future__ import annotations

import pytest
from _safety_helpers import PROPERTY
from hypothesis import given
from hypothesis import strategies as st

from roboassist_vla.safety.exceptions import InvalidConfigError
from roboassist_vla.safety.monitors.answer_schedule import CLOCK_TOLERANCE_S, AnswerSchedule, Release

EPS = CLOCK_TOLERANCE_S

seconds = st.floats(min_value=0.0, max_value=20.0, allow_nan=False)
timeouts = st.floats(min_value=1e-3, max_value=10.0, allow_nan=False)
latencies = st.none() | seconds
arrivals = st.none() | seconds


@st.composite
def schedules(draw: st.DrawFn, latency: st.SearchStrategy[float | None] = latencies) -> AnswerSchedule:
    return AnswerSchedule(draw(timeouts), draw(latency))


def _answer_time(schedule: AnswerSchedule, answered_after_s: float | None) -> float | None:
    """When the answer counts as arrived: the modelled latency in simulated time, else the physical one."""
    return schedule.latency_s if schedule.simulated else answered_after_s


@PROPERTY
@given(schedules(), seconds, arrivals)
def test_no_answer_after_the_deadline_and_no_timeout_before_it(s: AnswerSchedule, waited, answered) -> None:
    if answered is not None:
        waited = max(waited, answered)  # an answer is in only after it arrived
    release = s.release(waited, answered)
    arrived = _answer_time(s, answered)
    if release is Release.ANSWER:
        assert arrived is not None and arrived < s.timeout_s and arrived <= waited + EPS
    if release is Release.TIMEOUT:
        assert waited >= s.timeout_s - EPS or (arrived is not None and arrived >= s.timeout_s - EPS)
    if waited >= s.timeout_s:
        assert release is not Release.WAIT  # the loop hears something by the deadline


@PROPERTY
@given(schedules(latency=seconds), seconds, arrivals, arrivals)
def test_simulated_time_ignores_when_the_answer_physically_arrived(s: AnswerSchedule, waited, a, b) -> None:
    assert s.release(waited, a) is s.release(waited, b)


@PROPERTY
@given(schedules(latency=seconds), st.lists(seconds, min_size=1, max_size=30))
def test_simulated_answer_comes_exactly_at_its_latency_or_the_timeout(s: AnswerSchedule, times) -> None:
    # The first poll time at which the loop hears something is the first one at or after
    # min(L, timeout) (within the clock tolerance): the sim-time latency is the configured one.
    assert s.latency_s is not None
    due = min(s.latency_s, s.timeout_s)
    for waited in sorted(times):
        release = s.release(waited, None)
        assert (release is Release.WAIT) == (waited < due - EPS)
        if release is not Release.WAIT:
            answers = s.latency_s < s.timeout_s - EPS
            assert release is (Release.ANSWER if answers else Release.TIMEOUT)


def test_a_due_time_an_ulp_away_is_reached() -> None:
    waited = 10.1 - 10.0  # submitted at 10.0 s, polled at 10.1 s: 0.09999999999999964
    assert AnswerSchedule(1.0, 0.1).release(waited, None) is Release.ANSWER
    assert AnswerSchedule(0.1).release(waited, None) is Release.TIMEOUT
    assert AnswerSchedule(1.0, 0.1 + 2 * EPS).release(waited, None) is Release.WAIT


@PROPERTY
@given(schedules(), seconds, seconds, arrivals)
def test_a_release_never_goes_back_to_waiting(s: AnswerSchedule, w1, w2, answered) -> None:
    early, late = sorted((w1, w2))
    if answered is not None:
        early = max(early, answered)
        late = max(late, early)
    first = s.release(early, answered)
    if first is not Release.WAIT:
        assert s.release(late, answered) is first


@PROPERTY
@given(schedules(), seconds, seconds, st.booleans())
def test_the_slot_frees_once_and_for_good(s: AnswerSchedule, w1, w2, answered) -> None:
    early, late = sorted((w1, w2))
    if s.slot_free(early, answered):
        assert s.slot_free(late, answered)
    if s.simulated:
        assert s.slot_free(early, answered) == (early >= s.latency_s - EPS)  # the modelled request's end
    else:
        assert s.slot_free(early, answered) is answered  # the physical one


@pytest.mark.parametrize(
    ("timeout_s", "latency_s", "field"),
    [
        (0.0, None, "timeout_s"),
        (-1.0, None, "timeout_s"),
        (float("inf"), None, "timeout_s"),
        (float("nan"), None, "timeout_s"),
        (1.0, -0.1, "latency_s"),
        (1.0, float("inf"), "latency_s"),
        (1.0, float("nan"), "latency_s"),
        (1.0, "0.2", "latency_s"),
    ],
)
def test_invalid_schedules_are_refused(timeout_s, latency_s, field) -> None:
    with pytest.raises(InvalidConfigError, match=field):
        AnswerSchedule(timeout_s, latency_s)
