"""Inspire hand presets on the standing robot, in physics."""

import mujoco
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from roboassist_vla.control import (
    OPEN,
    PINCH,
    POWER_GRASP,
    ArmIK,
    CartesianArmController,
    ControlConfigError,
    HandController,
    HandPreset,
    PalmTarget,
    WholeBodyCommand,
    WholeBodyController,
)


@pytest.fixture(scope="module")
def hands(walking_stage):
    model, names = walking_stage
    return HandController(model, names)


def test_presets_map_to_the_servo_ranges(hands, walking_stage):
    model, _ = walking_stage
    opened, closed = hands.targets("right", OPEN), hands.targets("right", PINCH)  # pinch moves all six
    assert list(opened) == list(model.actuator(a).name for a in hands.hands["right"].actuators)
    for name in opened:
        lo, hi = model.actuator(name).ctrlrange
        assert opened[name] == lo and lo < closed[name] <= hi
    half = hands.targets("right", PINCH, blend=0.5)
    assert all(opened[n] < half[n] < closed[n] for n in opened)


def _tips_in_palm_frame(model, hand, targets):
    """Fingertip sites (name -> m, palm-site frame) with the servos at ``targets`` (couplings applied)."""
    data = mujoco.MjData(model)
    for name, angle in targets.items():
        data.qpos[model.jnt_qposadr[model.actuator(name).trnid[0]]] = angle
    for eq in range(model.neq):
        if model.eq_type[eq] == mujoco.mjtEq.mjEQ_JOINT:
            follower, leader = model.jnt_qposadr[[model.eq_obj1id[eq], model.eq_obj2id[eq]]]
            data.qpos[follower] = model.eq_data[eq][1] * data.qpos[leader]
    mujoco.mj_kinematics(model, data)
    site = data.site(hand.palm_site)
    rot = site.xmat.reshape(3, 3)
    return {t.split("_")[2]: rot.T @ (data.site(t).xpos - site.xpos) for t in hand.fingertip_sites}


def test_pinch_stands_the_thumb_under_the_palm_power_grasp_keeps_it_in_plane(hands, walking_stage):
    """Palm-site frame: x along the fingers, y the palm normal (site 2 cm off the palm), z thumbward."""
    model, _ = walking_stage
    hand = hands.hands["right"]
    thumb = _tips_in_palm_frame(model, hand, hands.targets("right", PINCH))["thumb"]
    assert 0.015 < thumb[1] < 0.03  # 3.5-5 cm below the palm surface: a post the fingertips close onto
    assert -0.02 < thumb[0] < 0.031 and abs(thumb[2]) < 0.015  # under the palm, mid-width
    for preset in (OPEN, POWER_GRASP):
        assert _tips_in_palm_frame(model, hand, hands.targets("right", preset))["thumb"][1] < -0.015


def test_close_curls_the_fingers_and_open_uncurls_them(controller, data, hands):
    controller.reset(data, seed=0)
    before = hands.flexion(data, "right")
    close = WholeBodyCommand(
        hand_targets={**hands.targets("right", POWER_GRASP), **hands.targets("left", PINCH)}
    )
    for _ in range(50):
        controller.step(data, close)
    closed = hands.flexion(data, "right")
    target = np.array(list(hands.targets("right", POWER_GRASP).values()))
    assert np.all(closed[2:] > before[2:] + 0.8)  # the four fingers curl by more than 0.8 rad
    np.testing.assert_allclose(closed, target, atol=0.1)  # and settle at the servo targets
    assert hands.flexion(data, "left")[2] > 0.5  # pinch: index half curled
    for _ in range(50):
        controller.step(data, WholeBodyCommand(hand_targets=hands.targets("right", OPEN)))
    assert np.all(hands.flexion(data, "right") < 0.1)


def test_preset_and_target_validation(hands):
    with pytest.raises(ControlConfigError):
        HandPreset("bad", (0.0, 0.0, 0.0, 0.0, 0.0, 1.5))
    with pytest.raises(ControlConfigError):
        hands.targets("left", OPEN, blend=2.0)
    with pytest.raises(ControlConfigError):
        hands.fraction_targets("left", [0.5] * 5)


@settings(max_examples=50, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    side=st.sampled_from(["left", "right"]), fractions=st.lists(st.floats(0.0, 1.0), min_size=6, max_size=6)
)
def test_fractions_of_inverts_fraction_targets(hands, side, fractions):
    targets = list(hands.fraction_targets(side, fractions).values())
    np.testing.assert_allclose(hands.fractions_of(side, targets), fractions, atol=1e-9)


def test_fractions_of_names_a_wrong_length(hands):
    with pytest.raises(ControlConfigError, match="targets"):
        hands.fractions_of("right", [0.1] * 5)


def test_closes_on_a_bottle_and_holds_it_through_a_10_cm_lift(bottle_stage, policy_files):
    """Palm beside a bottle on the table, fingers wrap it (grasp detected from contacts), arm lifts it."""
    model, names = bottle_stage
    data = mujoco.MjData(model)
    controller = WholeBodyController(model, names)
    ik = ArmIK(model, names)
    arm = CartesianArmController(ik)
    hands = HandController(model, names)
    controller.reset(data, seed=0)
    joint = model.jnt_qposadr[model.body("bottle").jntadr[0]]
    hand = hands.targets("right", OPEN)

    def run(seconds):
        for _ in range(round(seconds * 50)):
            targets = arm.step(data.qpos).joint_targets
            controller.step(data, WholeBodyCommand(joint_targets=targets, hand_targets=hand))

    def reach(world_point, seconds):
        base = ik.base_pose(data.qpos)
        local = tuple(base.inverse().apply(np.asarray(world_point)).tolist())
        arm.set_goal(data.qpos, PalmTarget("right", local, tuple(base.inverse().rotation().wxyz.tolist())))
        run(seconds)

    start = data.qpos[joint : joint + 3].copy()
    grasp = start + np.array([-0.01, -0.01, -0.03])  # palm site just behind, beside and below the centre
    reach([0.15, -0.30, start[2] - 0.01], 1.5)  # up from the rest pose, clear of the table edge
    reach(grasp + np.array([0.0, -0.09, 0.0]), 1.5)  # beside the bottle, palm facing it
    reach(grasp, 1.0)
    assert not hands.is_grasping(data, "right", "bottle_geom")
    for tick in range(25):
        hand = hands.targets("right", POWER_GRASP, blend=(tick + 1) / 25)
        run(0.02)
    run(0.3)
    assert hands.is_grasping(data, "right", "bottle_geom")
    assert {"thumb", "index", "middle", "palm"} <= hands.touching_digits(data, "right", "bottle_geom")
    grasped = data.qpos[joint : joint + 3].copy()
    assert np.linalg.norm(grasped - start) < 0.03  # wrapped where it stood, not knocked away

    arm.move_by(data.qpos, "right", (0.0, 0.0, 0.1))
    run(1.5)
    assert data.qpos[joint + 2] - grasped[2] > 0.09
    assert hands.is_grasping(data, "right", "bottle_geom")
    assert controller.policy.base_height_and_tilt(data)[0] > 0.7
