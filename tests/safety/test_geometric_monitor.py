"""Geometric L2 backend: ISO/TS 15066 speed-and-separation for the protected parts, approach speed and
posture for the receiving hand, sudden hand motion for every hand."""

from __future__ import annotations

import math

import numpy as np
import pytest
from _safety_helpers import FAST_PROPERTY, PROPERTY, status
from hypothesis import assume, given
from hypothesis import strategies as st

from roboassist_vla.safety import (
    BodyPart,
    Capsule,
    HandoverConfig,
    HandoverRegulator,
    InteractionState,
    Label,
    MotionCommand,
    NavigationConfig,
    NavigationRegulator,
    PartKind,
    SafetyArbiter,
)
from roboassist_vla.safety.exceptions import InvalidConfigError, InvalidSignalError
from roboassist_vla.safety.monitors import GeometricMonitor, closest_approach
from roboassist_vla.safety.monitors.geometric import RiskCause, pair_kinematics
from roboassist_vla.safety.monitors.separation import protective_separation
from roboassist_vla.safety.separation_config import SpeedSeparationConfig

ZERO = np.zeros(3)
SUDDEN, PROXIMITY, APPROACH = RiskCause.SUDDEN_HAND_MOTION, RiskCause.PROXIMITY, RiskCause.APPROACH
CFG = SpeedSeparationConfig()
MONITOR = GeometricMonitor(CFG)
LEVEL = np.array([0.2, 0.0, 0.0])  # a level limb segment, 20 cm long
UPRIGHT = np.array([0.0, 0.0, 0.2])


def _part(name: str, kind: PartKind, at, axis=UPRIGHT, radius: float = 0.05, v=ZERO) -> BodyPart:
    a = np.asarray(at, float)
    return BodyPart(name, kind, Capsule(a, a + np.asarray(axis, float), radius), np.asarray(v, float))


def _state(surgeon: list[BodyPart], robot: list[BodyPart], t: float = 0.0) -> InteractionState:
    return InteractionState(t, tuple(surgeon), tuple(robot))


ROBOT_HAND = _part("robot_hand", PartKind.ROBOT_HAND, [0.0, 0.0, 1.0])
ROBOT_ARM = _part("robot_forearm", PartKind.ROBOT_ARM, [-0.3, 0.0, 1.0])
ROBOT = [ROBOT_HAND, ROBOT_ARM]


def _assess(*surgeon: BodyPart, robot=ROBOT):
    return MONITOR.assess(None, _state(list(surgeon), list(robot), t=3.0))


def test_the_presenting_receiving_hand_may_touch_the_robot_when_slow() -> None:
    # The palm lies level 1 cm above the robot hand and closes at 0.3 m/s: the handover itself; its
    # fingers may also meet the robot's wrist.
    palm = _part("palm", PartKind.SURGEON_RECEIVING, [-0.1, 0.0, 1.31], LEVEL, v=[0.0, 0.0, -0.1])
    robot_hand = _part("robot_hand", PartKind.ROBOT_HAND, [0.0, 0.0, 1.0], v=[0.0, 0.0, 0.3])
    a = _assess(palm, robot=[robot_hand, ROBOT_ARM])
    assert a.label is Label.SAFE and a.confidence == 1.0 and a.observed_at_s == 3.0
    fingers = _part("fingers", PartKind.SURGEON_RECEIVING, [-0.3, 0.1, 1.0], LEVEL)
    assert _assess(fingers).label is Label.SAFE


def test_the_robot_hand_may_pass_the_non_receiving_forearm_a_few_cm_away_when_slow() -> None:
    # The rule this replaces (0.20 m with a 0.5 s look-ahead) stopped every handover here.
    forearm = _part("left_forearm", PartKind.SURGEON_BODY, [0.0, 0.15, 1.0], LEVEL, radius=0.04)
    robot_hand = _part("robot_hand", PartKind.ROBOT_HAND, [0.0, 0.0, 1.0], v=[0.0, 0.05, 0.0])
    d = 0.15 - 0.09  # 6 cm of surface gap
    assert protective_separation(0.0, 0.05, 0.05, CFG) < d
    assert _assess(forearm, robot=[robot_hand]).label is Label.SAFE


@pytest.mark.parametrize(
    ("surgeon", "cause"),
    [
        (_part("torso", PartKind.SURGEON_BODY, [0.12, 0.0, 1.0]), PROXIMITY),  # d = 0.02 m
        (_part("torso", PartKind.SURGEON_BODY, [0.20, 0.0, 1.0], v=[-0.9, 0.0, 0.0]), RiskCause.APPROACH),
        (_part("other_hand", PartKind.SURGEON_HAND, [-0.3, 0.11, 1.0]), PROXIMITY),  # 1 cm off
        (_part("receiving", PartKind.SURGEON_RECEIVING, [-0.3, 0.11, 1.0], [0.0, 0.1, 0.2]), PROXIMITY),
        (_part("receiving", PartKind.SURGEON_RECEIVING, [0.12, 0.0, 1.0], UPRIGHT), PROXIMITY),
        (_part("palm", PartKind.SURGEON_RECEIVING, [0.12, -0.05, 1.1], LEVEL, v=[-0.9, 0, 0]), APPROACH),
        (_part("palm", PartKind.SURGEON_RECEIVING, [0.3, 0.0, 1.1], LEVEL, v=[0.0, 1.2, 0.0]), SUDDEN),
        (_part("other_hand", PartKind.SURGEON_HAND, [0.4, 0.0, 1.0], v=[0.0, 0.0, 1.1]), SUDDEN),
    ],
)  # fmt: skip
def test_risk_rules(surgeon: BodyPart, cause: RiskCause) -> None:
    a = _assess(surgeon)
    assert a.label is Label.RISK and a.reason.startswith(str(cause)), a.reason


def test_the_robot_may_not_close_on_the_presenting_hand_faster_than_the_contact_speed() -> None:
    palm = _part("palm", PartKind.SURGEON_RECEIVING, [0.12, -0.05, 1.1], LEVEL)  # still, level, 3 cm
    fast = _part("robot_hand", PartKind.ROBOT_HAND, [0.0, 0.0, 1.0], v=[0.9, 0.0, 0.0])
    a = _assess(palm, robot=[fast])
    assert a.label is Label.RISK and a.reason.startswith(str(RiskCause.FAST_APPROACH)), a.reason
    slow = _part("robot_hand", PartKind.ROBOT_HAND, [0.0, 0.0, 1.0], v=[0.5, 0.0, 0.0])
    assert _assess(palm, robot=[slow]).label is Label.SAFE


def test_a_receiving_limb_that_does_not_present_is_protected_like_the_body() -> None:
    tilted = _part("palm", PartKind.SURGEON_RECEIVING, [0.12, 0.0, 1.0], [0.1, 0.0, 0.2])  # 63° from level
    assert "not presenting" in _assess(tilted).reason
    level = _part("palm", PartKind.SURGEON_RECEIVING, [0.12, 0.0, 1.0], LEVEL)
    assert _assess(level).label is Label.SAFE
    moving = _part("palm", PartKind.SURGEON_RECEIVING, [0.12, 0.0, 1.0], LEVEL, v=[0.0, 0.3, 0.0])
    assert "not presenting" in _assess(moving).reason  # level, but on its way somewhere


def test_thresholds_at_the_edge() -> None:
    gap = CFG.static_margin_m
    still_torso = _part("torso", PartKind.SURGEON_BODY, [0.1 + gap + 1e-9, 0.0, 1.0])  # d = S_p + ε
    assert _assess(still_torso).label is Label.SAFE
    inside = _part("torso", PartKind.SURGEON_BODY, [0.1 + gap - 1e-6, 0.0, 1.0])
    assert _assess(inside).label is Label.RISK
    fast_far_hand = _part("other_hand", PartKind.SURGEON_HAND, [0.61, 0.0, 1.0], v=[0.0, 2.0, 0.0])
    assert _assess(fast_far_hand).label is Label.SAFE  # beyond near_distance_m


def test_closest_approach_direction_points_away_from_surgeon() -> None:
    prox = closest_approach(_state([_part("hand", PartKind.SURGEON_HAND, [0.3, 0.0, 1.0])], ROBOT))
    assert prox.robot_part == "robot_hand" and prox.separation_m == pytest.approx(0.2)
    assert np.allclose(prox.away_direction, [-1.0, 0.0, 0.0])


def test_state_and_config_validation() -> None:
    with pytest.raises(InvalidSignalError, match="state"):
        MONITOR.assess(None, None)
    with pytest.raises(InvalidSignalError, match="surgeon"):
        _state([ROBOT_HAND], ROBOT)
    with pytest.raises(InvalidSignalError, match="velocity"):
        _part("x", PartKind.ROBOT_ARM, ZERO, v=[np.nan, 0.0, 0.0])
    with pytest.raises(InvalidSignalError, match="cfg"):
        GeometricMonitor(HandoverConfig())  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("field", "value"),
    [("reaction_time_s", -0.1), ("arm_decel_mps2", 0.0), ("human_uncertainty_m", math.nan),
     ("receiving_contact_speed_mps", math.inf), ("presenting_max_tilt_rad", 2.0), ("near_distance_m", True)],
)  # fmt: skip
def test_bad_config_names_the_field(field: str, value: object) -> None:
    with pytest.raises(InvalidConfigError, match=field):
        SpeedSeparationConfig(**{field: value})


# --------------------------------------------------------------------------------------------- properties
unit = st.floats(-1.0, 1.0, allow_nan=False)
speed = st.floats(0.0, 2.5, allow_nan=False)
kinds = st.sampled_from([PartKind.SURGEON_BODY, PartKind.SURGEON_HAND, PartKind.SURGEON_RECEIVING])


@st.composite
def vectors(draw: st.DrawFn, scale: float) -> np.ndarray:
    return np.array([draw(unit), draw(unit), draw(unit)]) * scale


@st.composite
def parts(draw: st.DrawFn, kind: st.SearchStrategy[PartKind], name: str) -> BodyPart:
    a = np.array([0.0, 0.0, 1.0]) + draw(vectors(0.6))
    axis = draw(vectors(0.2))
    return BodyPart(name, draw(kind), Capsule(a, a + axis, draw(st.floats(0.0, 0.1))), draw(vectors(1.5)))


@st.composite
def states(draw: st.DrawFn) -> InteractionState:
    surgeon = [draw(parts(kinds, f"s{i}")) for i in range(draw(st.integers(1, 5)))]
    robot_kind = st.sampled_from([PartKind.ROBOT_ARM, PartKind.ROBOT_HAND])
    robot = [draw(parts(robot_kind, f"r{i}")) for i in range(draw(st.integers(1, 5)))]
    return _state(surgeon, robot)


@PROPERTY
@given(states())
def test_pruning_never_changes_the_answer(state: InteractionState) -> None:
    assert MONITOR.risk_reason(state) == MONITOR.risk_reason(state, prune=False)


@PROPERTY
@given(states())
def test_closest_approach_is_the_smallest_pair_distance(state: InteractionState) -> None:
    brute = min(pair_kinematics(h, r).distance_m for h in state.surgeon for r in state.robot)
    assert closest_approach(state).separation_m == brute


@st.composite
def one_pair(draw: st.DrawFn) -> tuple[BodyPart, BodyPart, np.ndarray]:
    """A robot sphere at the origin and a surgeon part above it whose axis is level (so its closest
    point moves straight up when the part is lifted), with random velocities."""
    kind = draw(kinds)
    axis = np.array([draw(unit), draw(unit), 0.0]) * 0.2
    a = np.array([0.0, 0.0, draw(st.floats(0.001, 0.6))]) - axis / 2
    surgeon = BodyPart("s", kind, Capsule(a, a + axis, 0.03), draw(vectors(1.5)))
    robot = BodyPart("r", draw(st.sampled_from([PartKind.ROBOT_ARM, PartKind.ROBOT_HAND])),
                     Capsule(ZERO, ZERO, 0.04), draw(vectors(0.5)))  # fmt: skip
    return surgeon, robot, np.array([0.0, 0.0, 1.0])


def _label(surgeon: BodyPart, robot: BodyPart) -> Label:
    return MONITOR.assess(None, _state([surgeon], [robot])).label


def _moved(part: BodyPart, offset: np.ndarray | None = None, v_scale: float = 1.0) -> BodyPart:
    capsule = part.capsule if offset is None else part.capsule.translated(offset)
    return BodyPart(part.name, part.kind, capsule, part.velocity * v_scale)


@PROPERTY
@given(one_pair(), st.floats(0.0, 0.5))
def test_risk_is_monotone_in_separation(pair, lift: float) -> None:
    """Lifting the surgeon part away (same velocities, same direction of the pair) never turns a safe
    answer into risk, and closing in never turns a risk into safe."""
    surgeon, robot, up = pair
    if _label(surgeon, robot) is Label.SAFE:
        assert _label(_moved(surgeon, lift * up), robot) is Label.SAFE


@PROPERTY
@given(one_pair(), st.floats(1.0, 3.0), st.booleans())
def test_risk_is_monotone_in_speed(pair, k: float, scale_surgeon: bool) -> None:
    """Scaling up the velocity of a surgeon part that is not moving away (or of a robot part that is
    not moving away) never turns a risk into safe."""
    surgeon, robot, _ = pair
    n = pair_kinematics(surgeon, robot).direction
    assume(n is not None)
    assume(n @ surgeon.velocity >= 0.0 if scale_surgeon else -n @ robot.velocity >= 0.0)
    if _label(surgeon, robot) is Label.RISK:
        faster = (_moved(surgeon, v_scale=k), robot) if scale_surgeon else (surgeon, _moved(robot, v_scale=k))
        assert _label(*faster) is Label.RISK


@PROPERTY
@given(speed, speed, speed, st.floats(0.0, 1.0), st.integers(0, 2))
def test_protective_separation_is_non_decreasing_in_every_speed(v_h, v_r, extra, dv, which) -> None:
    total = v_r + extra
    base = protective_separation(v_h, v_r, total, CFG)
    more = [v_h, v_r, total]
    more[which] += dv
    if which == 1:
        more[2] += dv  # the directed speed never exceeds the total
    assert protective_separation(*more, CFG) >= base >= CFG.static_margin_m


@FAST_PROPERTY
@given(st.lists(states(), min_size=1, max_size=12))
def test_no_nominal_handover_motion_is_commanded_in_a_risk_state(sequence) -> None:
    """Monitor → regulator → arbiter: on every tick whose state the monitor judges risk, the arm gets
    no nominal target and the command is not nominal handover motion."""
    regulator = HandoverRegulator(HandoverConfig(resume_after_safe=1))
    arbiter = SafetyArbiter(NavigationRegulator.from_config(NavigationConfig()))
    nominal = MotionCommand(arm_targets=np.full(7, 0.1), handover_nominal=True)
    for k, state in enumerate(sequence):
        now = 0.1 * k
        state = InteractionState(now, state.surgeon, state.robot)
        assessment = MONITOR.assess(None, state)
        decision = regulator.step(now, assessment, closest_approach(state))
        out = arbiter.arbitrate(now, nominal, status(False, now), decision, 5.0).command
        if assessment.label is Label.RISK:
            assert not out.handover_nominal and out.arm_targets is None
