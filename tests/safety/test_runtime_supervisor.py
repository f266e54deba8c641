"""L3 supervisor on random proprioception sequences; latch semantics end to end; fault latency."""

from __future__ import annotations

import numpy as np
import pytest
from _safety_helpers import LINK_REGIONS, N_JOINTS, PROPERTY, QD_LIMITS, motion_commands, proprio
from hypothesis import given
from hypothesis import strategies as st

from roboassist_vla.safety import (
    HOLD,
    BodyRegion,
    HandoverDecision,
    HandoverMode,
    NavigationConfig,
    NavigationRegulator,
    RuntimeSupervisor,
    SafetyArbiter,
    SupervisorConfig,
    fault_injection,
)
from roboassist_vla.safety.exceptions import InvalidConfigError, InvalidSignalError


def _supervisor(**overrides: object) -> RuntimeSupervisor:
    return RuntimeSupervisor(SupervisorConfig(**overrides), QD_LIMITS, LINK_REGIONS)


# One tick: joint velocities mostly within limits with occasional bursts, forces mostly low with spikes.
ticks = st.tuples(
    st.lists(st.sampled_from([0.0, 0.3, -0.3, 1.0, -1.0, 6.0]), min_size=N_JOINTS, max_size=N_JOINTS),
    st.lists(
        st.sampled_from([0.0, 50.0, 145.0, 400.0]), min_size=len(LINK_REGIONS), max_size=len(LINK_REGIONS)
    ),
    st.booleans(),  # r_ext
)


@PROPERTY
@given(st.lists(ticks, min_size=1, max_size=80))
def test_supervisor_is_the_latch_of_the_detectors(seq: list) -> None:
    sup, prev_latched = _supervisor(), False
    for t, (qd, forces, recovery) in enumerate(seq):
        s = sup.step(proprio(t * 0.02, qd, forces), recovery=recovery)
        assert s.anomaly == (s.e_force or s.e_velocity or s.e_oscillation)
        assert s.latched == (s.anomaly or (prev_latched and not recovery))
        if recovery and s.anomaly:
            assert s.latched  # recovery with e = 1 does not unlatch
        assert s.terminate_skill == (s.latched and not prev_latched)
        assert sup.latched == s.latched
        prev_latched = s.latched


def test_recovery_refused_while_anomaly_persists_then_accepted() -> None:
    sup = _supervisor(force_persistence_ticks=1)
    hot, calm = [0.0, 0.0, 200.0, 0.0], [0.0] * 4
    assert sup.step(proprio(0.0, [0.0] * 4, hot)).latched
    refused = sup.step(proprio(0.02, [0.0] * 4, hot), recovery=True)
    assert refused.latched and "recovery refused" in refused.reason
    assert sup.step(proprio(0.04, [0.0] * 4, calm)).latched  # no recovery issued: stays latched
    released = sup.step(proprio(0.06, [0.0] * 4, calm), recovery=True)
    assert not released.latched and released.reason == "recovered by external reset"


def test_hold_posture_is_captured_at_latch_instant() -> None:
    sup = _supervisor()
    q0, q1 = np.arange(N_JOINTS, dtype=float), np.ones(N_JOINTS)
    sup.step(proprio(0.0, [9.0, 0, 0, 0], [0.0] * 4, q0))
    sup.step(proprio(0.02, [0.0] * 4, [0.0] * 4, q1))  # later postures do not move the hold target
    assert np.array_equal(sup.hold_posture, q0)
    sup.step(proprio(0.04, [0.0] * 4, [0.0] * 4, q1), recovery=True)
    assert sup.hold_posture is None


@pytest.mark.parametrize(
    ("make", "max_ticks"),
    [
        # Over the quasi-static hand limit: persistence 2 ⇒ latched one tick after the trigger.
        (lambda: fault_injection.force_spike(20, 4, 0, 5, 3, 150.0), 1),
        # Over the transient limit: latched in the trigger tick.
        (lambda: fault_injection.force_spike(20, 4, 2, 5, 1, 400.0), 0),
        # Blind-zone contact ramping to 200 N over 5 ticks on an arm link: over 150 N from the 4th ramp tick.
        (lambda: fault_injection.blind_zone_contact(30, 4, 3, 5, 200.0, ramp_ticks=5), 4),
    ],
)
def test_force_faults_latch_within_bound(make, max_ticks: int) -> None:
    trace = make()
    sup = _supervisor()
    latched_at = next(
        t for t in range(trace.n_ticks) if sup.step(proprio(t * 0.02, [0.0] * 4, trace.values[t])).latched
    )
    assert latched_at - trace.trigger_tick == max_ticks


def test_velocity_and_oscillation_faults_latch() -> None:
    burst = fault_injection.joint_velocity_burst(20, N_JOINTS, 1, 4, 2, 3.5)
    sup = _supervisor()
    flags = [sup.step(proprio(t * 0.02, burst.values[t], [0.0] * 4)).e_velocity for t in range(burst.n_ticks)]
    assert flags.index(True) == burst.trigger_tick  # zero ticks of latency
    osc = fault_injection.oscillation(60, N_JOINTS, 0, 5, 50, 1.5, 8.0)
    sup = _supervisor()
    flags = [sup.step(proprio(t * 0.02, osc.values[t], [0.0] * 4)).e_oscillation for t in range(osc.n_ticks)]
    first = flags.index(True)
    assert 0 < first - osc.trigger_tick <= 25  # within one detection window (0.5 s)
    assert not any(flags[: osc.trigger_tick])


def test_oscillation_watches_only_the_chosen_joints() -> None:
    """A walking robot's legs are left out of e^O (their gait is a limit cycle by design)."""
    cfg = SupervisorConfig()

    def first_flag(watched: list[int] | None, joint: int) -> tuple[int | None, str]:
        sup = RuntimeSupervisor(cfg, QD_LIMITS, LINK_REGIONS, oscillation_joints=watched)
        osc = fault_injection.oscillation(60, N_JOINTS, joint, 5, 50, 1.5, 8.0)
        for t in range(osc.n_ticks):
            status = sup.step(proprio(t * 0.02, osc.values[t], [0.0] * 4))
            if status.e_oscillation:
                return t, status.reason
        return None, ""

    assert first_flag(None, 2)[0] is not None
    assert first_flag([0, 1], 2) == (None, "")  # joint 2 is not watched: no e^O
    tick, reason = first_flag([1, 2], 2)
    assert tick is not None and "e^O joints [2]" in reason  # offenders named in the full joint order
    with pytest.raises(InvalidConfigError, match="oscillation_joints"):
        RuntimeSupervisor(cfg, QD_LIMITS, LINK_REGIONS, oscillation_joints=[N_JOINTS])
    with pytest.raises(InvalidConfigError, match="oscillation_joints"):
        RuntimeSupervisor(cfg, QD_LIMITS, LINK_REGIONS, oscillation_joints=[])


def test_input_validation() -> None:
    with pytest.raises(InvalidConfigError, match="link_regions"):
        RuntimeSupervisor(SupervisorConfig(), QD_LIMITS, ())
    with pytest.raises(InvalidConfigError, match="limits_rad_s"):
        RuntimeSupervisor(SupervisorConfig(), [1.0, 0.0], (BodyRegion.HAND,))
    with pytest.raises(InvalidSignalError, match="link_forces"):
        _supervisor().step(proprio(0.0, [0.0] * 4, [0.0] * 3))


@PROPERTY
@given(st.lists(ticks, min_size=1, max_size=60), st.data())
def test_no_motion_command_passes_while_latched_end_to_end(seq: list, data: st.DataObject) -> None:
    """Supervisor → arbiter on random signals and random commands: ℓ_t = 1 ⇒ the output is HOLD."""
    sup = _supervisor()
    arbiter = SafetyArbiter(NavigationRegulator.from_config(NavigationConfig()))
    nominal = HandoverDecision(0.0, HandoverMode.NOMINAL, None, 3, "")
    for t, (qd, forces, recovery) in enumerate(seq):
        s = sup.step(proprio(t * 0.02, qd, forces), recovery=recovery)
        cmd = data.draw(motion_commands())
        result = arbiter.arbitrate(t * 0.02, cmd, s, nominal, data.draw(st.floats(-1.0, 3.0)))
        assert (result.command is HOLD) == s.latched
        assert result.accepted != s.latched
        assert result.terminate_skill == s.terminate_skill


def test_bypassed_status_keeps_the_flags_and_never_latches() -> None:
    supervisor = _supervisor(force_persistence_ticks=1)
    forces = np.full(len(LINK_REGIONS), 1e4)  # above every transient limit: latches this tick
    status = supervisor.step(proprio(0.0, np.zeros(N_JOINTS), forces))
    assert status.latched and status.terminate_skill and status.e_force
    off = status.bypassed()
    assert (off.latched, off.terminate_skill, off.reason) == (False, False, "L3 off")
    assert (off.e_force, off.anomaly, off.timestamp_s) == (True, True, status.timestamp_s)
    assert status.latched  # the original is unchanged
