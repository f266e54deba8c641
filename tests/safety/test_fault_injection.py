"""Fault traces (shape, trigger) and the scenarios end to end through the safety layers."""

from __future__ import annotations

import numpy as np
import pytest
from _safety_helpers import LINK_REGIONS, N_JOINTS, QD_LIMITS, proprio, status

from roboassist_vla.safety import (
    Assessment,
    BaseVelocity,
    BodyPart,
    Capsule,
    Disc,
    HandoverConfig,
    HandoverMode,
    HandoverRegulator,
    InteractionState,
    Label,
    Layer,
    MotionCommand,
    NavigationConfig,
    NavigationRegulator,
    OrientedBox,
    PartKind,
    ProtectedRegion,
    RuntimeSupervisor,
    SafetyArbiter,
    SupervisorConfig,
    fault_injection,
)
from roboassist_vla.safety.exceptions import InvalidConfigError
from roboassist_vla.safety.fault_injection import FaultKind
from roboassist_vla.safety.monitors import GeometricMonitor, closest_approach


def test_trace_shapes_and_triggers() -> None:
    spike = fault_injection.force_spike(10, 3, 1, 4, 2, 200.0)
    assert (
        spike.values.shape == (10, 3)
        and spike.trigger_tick == 4
        and spike.trigger_time_s == pytest.approx(0.08)
    )
    assert (
        spike.values[:, 1].tolist() == [0, 0, 0, 0, 200, 200, 0, 0, 0, 0]
        and not spike.values[:, [0, 2]].any()
    )
    burst = fault_injection.joint_velocity_burst(6, 2, 0, 5, 4, -9.0)  # clipped at the trace end
    assert burst.values[:, 0].tolist() == [0, 0, 0, 0, 0, -9.0]
    osc = fault_injection.oscillation(40, 2, 1, 10, 20, 1.0, 5.0)
    assert osc.values[10, 1] == pytest.approx(1.0) and not osc.values[:10].any() and not osc.values[30:].any()
    blind = fault_injection.blind_zone_contact(10, 2, 0, 2, 100.0, ramp_ticks=4)
    assert blind.values[:, 0].tolist() == [0, 0, 25, 50, 75, 100, 100, 100, 100, 100]
    assert blind.kind is FaultKind.BLIND_ZONE_CONTACT and not blind.visible_to_cameras
    walk = fault_injection.surgeon_steps_into_path(100, [0, 0], [1, 0], 10, speed_mps=1.0)
    assert (
        walk.values.shape == (100, 2)
        and np.allclose(walk.values[10], [0, 0])
        and np.allclose(walk.values[-1], [1, 0])
    )
    assert np.allclose(walk.velocities[20], [1.0, 0.0]) and np.allclose(walk.velocities[-1], 0.0)


@pytest.mark.parametrize(
    ("call", "field"),
    [
        (lambda: fault_injection.force_spike(10, 3, 3, 0, 1, 1.0), "link"),
        (lambda: fault_injection.force_spike(10, 3, 0, 10, 1, 1.0), "start_tick"),
        (lambda: fault_injection.joint_velocity_burst(10, 3, 0, 0, 0, 1.0), "duration_ticks"),
        (lambda: fault_injection.oscillation(10, 3, 0, 0, 5, 1.0, 30.0), "frequency_hz"),
        (lambda: fault_injection.sudden_hand_motion(10, [0, 0, 0], [0, 0, 0], 0), "end"),
    ],
)
def test_bad_fault_parameters_are_named(call, field: str) -> None:
    with pytest.raises(InvalidConfigError) as info:
        call()
    assert info.value.field == field


def test_surgeon_stepping_into_path_stops_the_base() -> None:
    """The robot walks +x at 0.4 m/s; the surgeon steps onto its path; L1 ramps down and stops."""
    nav = NavigationRegulator.from_config(NavigationConfig())
    arbiter = SafetyArbiter(nav)
    table = OrientedBox(np.array([5.0, 3.0]), np.array([1.0, 0.5]))
    walk = fault_injection.surgeon_steps_into_path(600, [2.0, 2.0], [2.0, 0.0], 20, speed_mps=1.0)
    robot, speeds, clearances = np.zeros(2), [], []
    for t in range(walk.n_ticks):
        d = ProtectedRegion((table, Disc(walk.values[t], 0.35))).clearance(robot)
        cmd = MotionCommand(base=BaseVelocity(0.4, 0.0, 0.0), hand_targets=np.zeros(7))  # transporting
        out = arbiter.arbitrate(t * walk.dt_s, cmd, status(False), None, d).command
        robot = robot + walk.dt_s * np.array([out.base.vx, out.base.vy])
        speeds.append(out.base.vx)
        clearances.append(d)
    arrived = 20 + 100  # 2 m at 1 m/s
    assert speeds[0] == pytest.approx(0.4) and speeds[-1] < 0.01  # from full speed to (asymptotically) a stop
    assert all(v1 <= v0 + 1e-12 for v0, v1 in zip(speeds[arrived:], speeds[arrived + 1 :], strict=False))
    assert min(clearances) > NavigationConfig().d_stop_m  # never inside the stop band, let alone Ω_op
    assert arbiter.log.response_time_s(walk.trigger_time_s, Layer.L1_NAVIGATION) is not None


def _handover_state(t: float, hand_xyz: np.ndarray, hand_v: np.ndarray) -> InteractionState:
    hand = BodyPart(
        "surgeon_hand",
        PartKind.SURGEON_HAND,
        Capsule(hand_xyz, hand_xyz + np.array([0.0, 0.0, 0.1]), 0.04),
        hand_v,
    )
    torso = BodyPart(
        "torso",
        PartKind.SURGEON_BODY,
        Capsule(np.array([1.2, 0, 0.9]), np.array([1.2, 0, 1.5]), 0.18),
        np.zeros(3),
    )
    robot_hand = BodyPart(
        "right_hand",
        PartKind.ROBOT_HAND,
        Capsule(np.array([0.5, 0, 1.0]), np.array([0.55, 0, 1.0]), 0.05),
        np.zeros(3),
    )
    return InteractionState(t, (hand, torso), (robot_hand,))


def test_sudden_hand_motion_pauses_and_backs_off_then_resumes() -> None:
    dart = fault_injection.sudden_hand_motion(80, [0.9, 0.0, 1.0], [0.75, 0.0, 1.0], 30, speed_mps=1.5)
    monitor, reg = GeometricMonitor(), HandoverRegulator(HandoverConfig(resume_after_safe=3))
    arbiter = SafetyArbiter(NavigationRegulator.from_config(NavigationConfig()))
    nominal_cmd = MotionCommand(arm_targets=np.full(7, 0.1), handover_nominal=True)
    modes = []
    for t in range(dart.n_ticks):
        now = t * dart.dt_s
        state = _handover_state(now, dart.values[t], dart.velocities[t])
        decision = reg.step(now, monitor.assess(None, state), closest_approach(state))
        out = arbiter.arbitrate(now, nominal_cmd, status(False), decision, 5.0).command
        modes.append(decision.mode)
        if decision.mode is HandoverMode.AVOIDING and decision.ee_velocity.any():
            assert out.ee_velocity[0] < 0  # retreat away from the surgeon (−x)
    assert modes[2] is HandoverMode.NOMINAL and all(
        m is HandoverMode.NOMINAL for m in modes[2 : dart.trigger_tick]
    )
    first_avoid = modes.index(HandoverMode.AVOIDING)
    assert first_avoid == dart.trigger_tick  # the first fast sample is judged risk
    assert modes[-1] is HandoverMode.NOMINAL  # settled hand ⇒ resumed after K fresh safes
    assert arbiter.log.response_time_s(dart.trigger_time_s, Layer.L2_INTERACTION) == 0.0


def test_blind_zone_contact_is_caught_by_l3_only() -> None:
    """The cameras see nothing (the visual monitor keeps saying safe); L3's force detector latches."""
    contact = fault_injection.blind_zone_contact(40, len(LINK_REGIONS), 2, 10, 250.0, ramp_ticks=5)
    sup = RuntimeSupervisor(SupervisorConfig(), QD_LIMITS, LINK_REGIONS)
    arbiter = SafetyArbiter(NavigationRegulator.from_config(NavigationConfig()))
    reg = HandoverRegulator()
    for t in range(contact.n_ticks):
        now = t * contact.dt_s
        blind_monitor = Assessment(Label.SAFE, 0.9, 0.0, now, "visual", "nothing visible")
        decision = reg.step(now, blind_monitor)
        s = sup.step(proprio(now, np.zeros(N_JOINTS), contact.values[t]))
        out = arbiter.arbitrate(
            now, MotionCommand(arm_targets=np.zeros(7), handover_nominal=True), s, decision, 5.0
        )
        if t >= 3:
            assert decision.mode is HandoverMode.NOMINAL  # L2 alone would have continued
    assert out.command.hold and not out.accepted
    latency_s = arbiter.log.response_time_s(contact.trigger_time_s, Layer.L3_SUPERVISOR)
    # 250 N ramp over 5 ticks: 150 N exceeded at the 4th tick (200 N), persistence 2 ⇒ latched on the 5th.
    assert latency_s == pytest.approx(4 * contact.dt_s)
