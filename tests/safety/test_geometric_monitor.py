"""Geometric L2 backend: proximity, approach and sudden-hand-motion rules on capsules."""

from __future__ import annotations

import numpy as np
import pytest

from roboassist_vla.safety import BodyPart, Capsule, GeometricMonitorConfig, InteractionState, Label, PartKind
from roboassist_vla.safety.exceptions import InvalidSignalError
from roboassist_vla.safety.monitors import GeometricMonitor, closest_approach

ZERO = np.zeros(3)


def _part(name: str, kind: PartKind, x: float, y: float = 0.0, radius: float = 0.05, v=ZERO) -> BodyPart:
    a = np.array([x, y, 1.0])
    return BodyPart(name, kind, Capsule(a, a + np.array([0.0, 0.0, 0.2]), radius), np.asarray(v, float))


def _state(surgeon: list[BodyPart], robot: list[BodyPart], t: float = 0.0) -> InteractionState:
    return InteractionState(t, tuple(surgeon), tuple(robot))


ROBOT = [_part("right_hand", PartKind.ROBOT_HAND, 0.0), _part("right_forearm", PartKind.ROBOT_ARM, -0.3)]
MONITOR = GeometricMonitor(GeometricMonitorConfig())


def test_receiving_hand_at_the_robot_hand_is_safe_when_slow() -> None:
    hand = _part("surgeon_hand", PartKind.SURGEON_HAND, 0.12, v=[-0.3, 0.0, 0.0])  # 2 cm gap, reaching slowly
    a = MONITOR.assess(None, _state([hand], ROBOT, t=3.0))
    assert a.label is Label.SAFE and a.confidence == 1.0 and a.observed_at_s == 3.0


@pytest.mark.parametrize(
    ("surgeon", "reason"),
    [
        (_part("torso", PartKind.SURGEON_BODY, 0.29), "proximity"),  # 0.19 m < 0.20 m
        (_part("torso", PartKind.SURGEON_BODY, 0.5, v=[-0.6, 0.0, 0.0]), "approach"),  # 0.4 − 0.2 ≤ 0.6 · 0.5
        (_part("surgeon_hand", PartKind.SURGEON_HAND, -0.3, y=0.13), "proximity"),  # 0.03 m from the forearm
        (_part("surgeon_hand", PartKind.SURGEON_HAND, 0.3, v=[-1.2, 0.0, 0.0]), "sudden hand motion"),
    ],
)
def test_risk_rules(surgeon: BodyPart, reason: str) -> None:
    a = MONITOR.assess(None, _state([surgeon], ROBOT))
    assert a.label is Label.RISK and a.reason.startswith(reason)


def test_thresholds_are_strict_at_the_edge() -> None:
    torso_at_limit = _part("torso", PartKind.SURGEON_BODY, 0.30 + 1e-9)  # d = 0.20 m + ε, still
    assert MONITOR.assess(None, _state([torso_at_limit], ROBOT)).label is Label.SAFE
    fast_far_hand = _part(
        "surgeon_hand", PartKind.SURGEON_HAND, 0.61, v=[0.0, 2.0, 0.0]
    )  # beyond near_distance
    assert MONITOR.assess(None, _state([fast_far_hand], ROBOT)).label is Label.SAFE


def test_closest_approach_direction_points_away_from_surgeon() -> None:
    prox = closest_approach(_state([_part("surgeon_hand", PartKind.SURGEON_HAND, 0.3)], ROBOT))
    assert prox.robot_part == "right_hand" and prox.separation_m == pytest.approx(0.2)
    assert np.allclose(prox.away_direction, [-1.0, 0.0, 0.0])


def test_state_validation() -> None:
    with pytest.raises(InvalidSignalError, match="state"):
        MONITOR.assess(None, None)
    with pytest.raises(InvalidSignalError, match="surgeon"):
        _state([ROBOT[0]], ROBOT)
    with pytest.raises(InvalidSignalError, match="velocity"):
        _part("x", PartKind.ROBOT_ARM, 0.0, v=[np.nan, 0.0, 0.0])
