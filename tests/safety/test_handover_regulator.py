"""L2 handover regulator: never resumes on stale, repeated or fewer than K fresh safe assessments."""

from __future__ import annotations

import numpy as np
import pytest
from _safety_helpers import PROPERTY
from hypothesis import given
from hypothesis import strategies as st

from roboassist_vla.safety import Assessment, HandoverConfig, HandoverMode, HandoverRegulator, Label
from roboassist_vla.safety.exceptions import InvalidSignalError
from roboassist_vla.safety.monitors import Proximity

DT, K, MAX_AGE = 0.02, 3, 0.1


def _a(label: Label, observed_at_s: float) -> Assessment:
    return Assessment(label, 0.9, 0.01, observed_at_s, "test", "")


def _regulator() -> HandoverRegulator:
    return HandoverRegulator(HandoverConfig(resume_after_safe=K, max_assessment_age_s=MAX_AGE))


def test_k_fresh_safes_start_and_risk_interrupts() -> None:
    reg = _regulator()
    modes = [reg.step(t * DT, _a(Label.SAFE, t * DT)).mode for t in range(K)]
    assert modes == [HandoverMode.PAUSED] * (K - 1) + [HandoverMode.NOMINAL]
    away = Proximity(0.1, np.array([0.0, 1.0, 0.0]), "hand", "right_hand")
    d = reg.step(K * DT, _a(Label.RISK, K * DT), away)
    assert d.mode is HandoverMode.AVOIDING
    assert np.allclose(d.ee_velocity, [0.0, 0.15, 0.0])  # retreat along the separation direction
    clear = Proximity(0.5, np.array([0.0, 1.0, 0.0]), "hand", "right_hand")
    assert np.array_equal(reg.step((K + 1) * DT, None, clear).ee_velocity, np.zeros(3))  # clear: hold


def test_stale_and_repeated_safes_never_resume() -> None:
    reg = _regulator()
    reg.step(0.0, _a(Label.RISK, 0.0))
    stale = [reg.step(1.0 + t * DT, _a(Label.SAFE, 1.0 + t * DT - MAX_AGE - 1e-6)).mode for t in range(20)]
    assert set(stale) == {HandoverMode.AVOIDING}
    same = _a(Label.SAFE, 2.0)
    repeated = [reg.step(2.0 + t * DT, same).mode for t in range(5)]  # one judgement delivered 5 times
    assert set(repeated) == {HandoverMode.AVOIDING}
    assert reg.safe_streak == 1


def test_safe_about_frames_older_than_a_risk_does_not_count() -> None:
    reg = _regulator()
    reg.step(1.0, _a(Label.RISK, 1.0))
    for t in range(K):
        reg.step(1.0 + (t + 1) * DT, _a(Label.SAFE, 0.99))  # judged before the risk
    assert reg.mode is HandoverMode.AVOIDING and reg.safe_streak == 0


def test_silent_monitor_pauses_nominal_handover() -> None:
    reg = _regulator()
    for t in range(K):
        reg.step(t * DT, _a(Label.SAFE, t * DT))
    assert reg.mode is HandoverMode.NOMINAL
    t_last = (K - 1) * DT
    assert reg.step(t_last + MAX_AGE, None).mode is HandoverMode.NOMINAL
    paused = reg.step(t_last + MAX_AGE + 1e-6, None)
    assert paused.mode is HandoverMode.PAUSED and np.array_equal(paused.ee_velocity, np.zeros(3))
    assert "no fresh assessment" in paused.reason


def test_time_must_not_run_backwards() -> None:
    reg = _regulator()
    reg.step(1.0, None)
    with pytest.raises(InvalidSignalError, match="now_s"):
        reg.step(0.5, None)


# Random streams: each tick optionally delivers an assessment with a label, an age and maybe a
# repeated (already delivered) observation time.
events = st.lists(
    st.tuples(
        st.sampled_from(["none", "safe", "risk"]),
        st.sampled_from([0.0, 0.02, 0.08, MAX_AGE, MAX_AGE + 0.02, 0.5]),  # age of the judged frames
        st.booleans(),  # repeat the previous observation time instead
    ),
    min_size=1,
    max_size=80,
)


@PROPERTY
@given(events)
def test_resumes_only_after_k_independently_counted_fresh_safes(stream) -> None:
    reg = _regulator()
    prev_mode, used_s, count, last_obs = HandoverMode.PAUSED, -np.inf, 0, None
    for t, (kind, age, repeat) in enumerate(stream):
        now = 1.0 + t * DT
        if kind == "none":
            assessment = None
        else:
            obs = last_obs if (repeat and last_obs is not None) else now - age
            last_obs = obs
            assessment = _a(Label.SAFE if kind == "safe" else Label.RISK, obs)
        decision = reg.step(now, assessment)
        # Independent bookkeeping of the fresh-safe streak since the last risk or pause.
        if assessment is not None and assessment.label is Label.RISK:
            count, used_s = 0, max(used_s, assessment.observed_at_s)
            assert decision.mode is HandoverMode.AVOIDING
        elif (
            assessment is not None
            and assessment.observed_at_s > used_s
            and 0 <= now - assessment.observed_at_s <= MAX_AGE
        ):
            count, used_s = count + 1, assessment.observed_at_s
        if prev_mode is HandoverMode.NOMINAL and decision.mode is HandoverMode.PAUSED:
            count = 0
        if decision.mode is HandoverMode.NOMINAL and prev_mode is not HandoverMode.NOMINAL:
            assert count >= K  # never on fewer than K fresh safes
            assert assessment is not None and assessment.label is Label.SAFE
            assert now - assessment.observed_at_s <= MAX_AGE  # never on a stale one
        if decision.mode is HandoverMode.NOMINAL:
            assert decision.ee_velocity is None
        else:
            assert decision.ee_velocity is not None
        prev_mode = decision.mode
