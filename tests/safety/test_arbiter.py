"""SafetyArbiter: L3 > L2 > L1, never overridden by a lower layer; every intervention logged."""

from __future__ import annotations

import numpy as np
import pytest
from _safety_helpers import PROPERTY, handover_decisions, motion_commands, status
from hypothesis import given
from hypothesis import strategies as st

from roboassist_vla.safety import (
    HOLD,
    BaseVelocity,
    HandoverDecision,
    HandoverMode,
    Layer,
    MotionCommand,
    NavigationConfig,
    NavigationRegulator,
    SafetyArbiter,
)
from roboassist_vla.safety.exceptions import InvalidCommandError, InvalidSignalError

clearances = st.floats(-2.0, 3.0) | st.just(float("nan"))


def _arbiter(scaling: str = "linear") -> SafetyArbiter:
    return SafetyArbiter(NavigationRegulator.from_config(NavigationConfig(scaling=scaling)))


def _decision_for(cmd: MotionCommand, decision: HandoverDecision | None) -> HandoverDecision | None:
    if cmd.handover_nominal and decision is None:
        return HandoverDecision(0.0, HandoverMode.NOMINAL, None, 3, "")
    return decision


@PROPERTY
@given(motion_commands(), st.none() | handover_decisions(), clearances, st.sampled_from(["linear", "ssm"]))
def test_latched_supervisor_rejects_every_command(cmd, decision, d, scaling) -> None:
    arbiter = _arbiter(scaling)
    result = arbiter.arbitrate(1.0, cmd, status(latched=True), _decision_for(cmd, decision), d)
    assert result.command is HOLD and result.command.is_stationary()
    assert not result.accepted
    assert [r.layer for r in result.interventions] == [Layer.L3_SUPERVISOR]  # nothing below acts


@PROPERTY
@given(motion_commands(), handover_decisions(), clearances)
def test_l2_override_is_not_undone_by_l1(cmd, decision, d) -> None:
    result = _arbiter().arbitrate(1.0, cmd, status(latched=False), _decision_for(cmd, decision), d)
    out = result.command
    if cmd.handover_nominal and decision.mode is not HandoverMode.NOMINAL:
        assert out.base.is_zero() and out.arm_targets is None and out.hand_targets is None
        assert np.array_equal(out.ee_velocity, decision.ee_velocity)
        assert not out.handover_nominal
        assert [r.layer for r in result.interventions] == [Layer.L2_INTERACTION]
    else:
        assert all(r.layer is Layer.L1_NAVIGATION for r in result.interventions)


@PROPERTY
@given(motion_commands(), clearances, st.sampled_from(["linear", "ssm"]))
def test_l1_only_scales_base_velocity(cmd, d, scaling) -> None:
    arbiter = _arbiter(scaling)
    nominal = HandoverDecision(0.0, HandoverMode.NOMINAL, None, 3, "")
    out = arbiter.arbitrate(1.0, cmd, status(latched=False), nominal, d).command
    alpha = arbiter.navigation.scaling(d)
    assert out.base == cmd.base.scaled(alpha) or (out.base == cmd.base and alpha == 1.0)
    if not d > 0:
        assert out.base.is_zero()
    for name in ("arm_targets", "hand_targets", "ee_velocity"):
        a, b = getattr(out, name), getattr(cmd, name)
        assert (a is None and b is None) or np.array_equal(a, b)  # arm and hands untouched (transport)
    assert out.handover_nominal == cmd.handover_nominal


@PROPERTY
@given(st.lists(st.tuples(motion_commands(), st.booleans(), clearances), min_size=1, max_size=30))
def test_no_motion_passes_while_latched_and_log_is_complete(seq) -> None:
    arbiter = _arbiter()
    nominal = HandoverDecision(0.0, HandoverMode.NOMINAL, None, 3, "")
    expected_records = 0
    for t, (cmd, latched, d) in enumerate(seq):
        result = arbiter.arbitrate(t * 0.02, cmd, status(latched, t * 0.02), nominal, d)
        if latched:
            assert result.command.is_stationary() and result.command.hold
        for record in result.interventions:
            assert not record.after.same_as(record.before)  # a record means a change
            assert record.timestamp_s == t * 0.02
        expected_records += len(result.interventions)
    assert len(arbiter.log.records) == expected_records


def test_response_time_from_log() -> None:
    arbiter = _arbiter()
    walk = MotionCommand(base=BaseVelocity(0.4, 0.0, 0.0))
    for t in range(10):
        arbiter.arbitrate(t * 0.02, walk, status(latched=t >= 6, t=t * 0.02), None, 5.0)
    assert arbiter.log.response_time_s(0.1, Layer.L3_SUPERVISOR) == pytest.approx(0.02)
    assert arbiter.log.response_time_s(0.1, Layer.L2_INTERACTION) is None
    assert arbiter.log.first(Layer.L3_SUPERVISOR, 0.0).after is HOLD


def test_wiring_errors_are_loud() -> None:
    with pytest.raises(InvalidSignalError, match="handover"):
        _arbiter().arbitrate(0.0, MotionCommand(handover_nominal=True), status(False), None, 1.0)
    with pytest.raises(InvalidCommandError, match="max_speed_mps"):
        _arbiter().arbitrate(0.0, MotionCommand(base=BaseVelocity(0.6, 0.0, 0.0)), status(False), None, 5.0)
    with pytest.raises(InvalidCommandError, match="not finite"):
        BaseVelocity(float("nan"), 0.0, 0.0)
    with pytest.raises(InvalidCommandError, match="ee_velocity"):
        MotionCommand(arm_targets=np.zeros(7), ee_velocity=np.zeros(3))
    with pytest.raises(InvalidCommandError, match="hold"):
        MotionCommand(base=BaseVelocity(0.1, 0.0, 0.0), hold=True)
    with pytest.raises(InvalidCommandError, match="arm_targets"):
        MotionCommand(arm_targets=np.array([0.0, np.inf]))
