"""Shared strategies and builders for the safety tests (not a test module)."""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st

from roboassist_vla.safety import (
    BaseVelocity,
    BodyRegion,
    HandoverDecision,
    HandoverMode,
    MotionCommand,
    Proprioception,
    SupervisorStatus,
)

# Property tests: no per-example deadline (CI machines vary), example counts sized so the whole
# tests/safety suite stays well under a minute on 2 cores.
PROPERTY = settings(deadline=None, max_examples=150, suppress_health_check=[HealthCheck.too_slow])
FAST_PROPERTY = settings(deadline=None, max_examples=60, suppress_health_check=[HealthCheck.too_slow])

N_JOINTS = 4
LINK_REGIONS = (BodyRegion.HAND, BodyRegion.HAND, BodyRegion.ARM, BodyRegion.ARM)
QD_LIMITS = np.array([2.0, 3.0, 4.0, 5.0])

finite = st.floats(min_value=-1e3, max_value=1e3, allow_nan=False, allow_infinity=False)
speeds = st.floats(min_value=-0.35, max_value=0.35, allow_nan=False)


@st.composite
def base_velocities(draw: st.DrawFn) -> BaseVelocity:
    return BaseVelocity(draw(speeds), draw(speeds), draw(st.floats(-1.0, 1.0)))


def _optional_vector(n: int) -> st.SearchStrategy[np.ndarray | None]:
    return st.none() | st.lists(st.floats(-3.0, 3.0), min_size=n, max_size=n).map(np.array)


@st.composite
def motion_commands(draw: st.DrawFn) -> MotionCommand:
    use_ee = draw(st.booleans())
    return MotionCommand(
        base=draw(base_velocities()),
        arm_targets=None if use_ee else draw(_optional_vector(7)),
        hand_targets=draw(_optional_vector(7)),
        ee_velocity=draw(_optional_vector(3)) if use_ee else None,
        handover_nominal=draw(st.booleans()),
    )


def status(latched: bool, t: float = 0.0, anomaly: bool | None = None) -> SupervisorStatus:
    e = latched if anomaly is None else anomaly
    return SupervisorStatus(t, e, False, False, e, latched, False, latched, "test")


@st.composite
def handover_decisions(draw: st.DrawFn) -> HandoverDecision:
    mode = draw(st.sampled_from(HandoverMode))
    ee = (
        None
        if mode is HandoverMode.NOMINAL
        else np.array(draw(st.lists(st.floats(-0.2, 0.2), min_size=3, max_size=3)))
    )
    return HandoverDecision(0.0, mode, ee, 0, "test")


def proprio(
    t: float, qd: np.ndarray | list[float], forces: np.ndarray | list[float], q: np.ndarray | None = None
) -> Proprioception:
    return Proprioception(t, np.asarray(qd, dtype=float), np.asarray(forces, dtype=float), q)
