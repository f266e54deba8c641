"""Palm-site IK with mink: a grid of reachable targets within 1 cm, unreachable ones reported; the
recorded solutions of reachable targets kept; a deterministic, settling, continuous best effort on
unreachable ones; the forearm and hand kept above every table top of the operating room."""

import itertools
import json
import math
from pathlib import Path

import mink
import mujoco
import numpy as np
import pytest

from roboassist_vla.control import (
    ArmIK,
    ArmIKConfig,
    ControlConfigError,
    IKResult,
    PalmTarget,
    UnreachableTarget,
)
from roboassist_vla.control.locomotion_policy import LocomotionPolicy

from .ik_scenes import at_table, forearm_and_hand_clearance, operating_room, table_tops, top_height

# Robot (pelvis) frame, m: 0.25-0.35 m in front of the pelvis, hands at and above table height.
GRID = list(itertools.product((0.25, 0.3, 0.35), (0.12, 0.22), (0.0, 0.1, 0.2)))
PALM_DOWN = (0.7071068, 0.0, 0.7071068, 0.0)  # site frame pitched 90 degrees about y
# The grasp experts' top grasp: wrist frame turned -90 degrees about x (palm normal -> -z).
PALM_DOWN_WRIST = tuple(mink.SO3.from_x_radians(-math.pi / 2.0).wxyz.tolist())


@pytest.fixture(scope="module")
def standing(walking_stage, policy_files):
    """The robot in the policy's default standing pose (kinematic: IK needs no physics)."""
    model, names = walking_stage
    data = mujoco.MjData(model)
    LocomotionPolicy(model).place_standing(data)
    return model, names, data


@pytest.mark.parametrize("side", ["left", "right"])
def test_reaches_a_grid_of_targets_within_1_cm(standing, side):
    model, names, data = standing
    ik = ArmIK(model, names)
    sign = 1.0 if side == "left" else -1.0
    for x, y, z in GRID:
        result = ik.solve(data.qpos, [PalmTarget(side, (x, sign * y, z))])
        assert result.reachable, (x, y, z, result.position_error)
        assert result.position_error[side] < 0.01
        # The answer is checked independently of the solver: forward kinematics of the joint targets.
        q = data.qpos.copy()
        for joint, angle in result.joint_targets.items():
            q[model.jnt_qposadr[model.joint(joint).id]] = angle
        reached = ik.palm_pose(q, side).translation()
        assert np.linalg.norm(reached - (x, sign * y, z)) < 0.01


def test_reaches_both_palms_with_orientation(standing):
    model, names, data = standing
    ik = ArmIK(model, names)
    targets = [PalmTarget("right", (0.3, -0.15, 0.1), PALM_DOWN), PalmTarget("left", (0.3, 0.15, 0.1))]
    result = ik.solve(data.qpos, targets)
    assert result.reachable
    assert result.orientation_error["right"] < 0.05 and result.position_error["left"] < 0.01
    assert set(result.joint_targets) == {j for side in ("left", "right") for j in ik.active_joints([side])}


def test_reports_and_raises_on_an_unreachable_target(standing):
    model, names, data = standing
    ik = ArmIK(model, names)
    far = PalmTarget("right", (1.0, -0.2, 0.1))
    result = ik.solve(data.qpos, [far])
    assert result.unreachable == ("right",)
    assert result.position_error["right"] > 0.3
    with pytest.raises(UnreachableTarget, match="right_hand_grasp_site unreachable"):
        ik.solve(data.qpos, [far], strict=True)


def test_the_waist_extends_the_reach(standing):
    model, names, data = standing
    target = [PalmTarget("right", (0.5, -0.2, 0.1))]
    assert not ArmIK(model, names).solve(data.qpos, target).reachable
    with_waist = ArmIK(model, names, ArmIKConfig(use_waist=True)).solve(data.qpos, target)
    assert with_waist.reachable and "waist_pitch_joint" in with_waist.joint_targets


def test_a_seed_outside_the_joint_range_is_clipped(standing):
    model, names, data = standing
    q = data.qpos.copy()
    elbow = model.joint("right_elbow_joint")
    q[model.jnt_qposadr[elbow.id]] = elbow.range[1] + 0.01  # settled joints can sit a hair out of range
    result = ArmIK(model, names).solve(q, [PalmTarget("right", (0.3, -0.15, 0.1))])
    assert result.reachable


def test_delta_target_moves_the_current_palm_pose(standing):
    model, names, data = standing
    ik = ArmIK(model, names)
    now = ik.palm_pose(data.qpos, "left").translation()
    target = ik.delta_target(data.qpos, "left", (0.05, 0.0, 0.1))
    np.testing.assert_allclose(target.position, now + np.array([0.05, 0.0, 0.1]))
    assert ik.solve(data.qpos, [target]).reachable


def test_target_validation():
    with pytest.raises(ControlConfigError):
        PalmTarget("middle", (0.3, 0.0, 0.1))
    with pytest.raises(ControlConfigError):
        PalmTarget("left", (0.3, 0.0, 0.1), (1.0, 1.0, 0.0, 0.0))


# --- the recorded behaviour: reachable targets keep their solutions ----------------------------
REFERENCE = json.loads((Path(__file__).parent / "arm_ik_reference.json").read_text())["cases"]
TABLES = ("operating_table", "handover_table", "sterile_table")


ARM_LINKS = ("elbow_link", "wrist_yaw_link")


def _arm_points(ik: ArmIK, qpos: np.ndarray, sides) -> np.ndarray:
    """World positions (m) of each side's palm site, elbow and wrist at ``qpos``: the arm's posture."""
    model, data = ik.model, ik.configuration.data
    ik.base_pose(qpos)  # forward kinematics at qpos, mocap pelvis included
    points = []
    for side in sides:
        points.append(data.site_xpos[model.site(ik.sites[side]).id].copy())
        points += [data.xpos[model.body(f"{side}_{link}").id].copy() for link in ARM_LINKS]
    return np.array(points)


def _displacement(ik: ArmIK, qpos: np.ndarray, recorded: np.ndarray, sides) -> np.ndarray:
    """How far (m) each palm, elbow and wrist of ``sides`` is at ``qpos`` from where it is at ``recorded``."""
    return np.linalg.norm(_arm_points(ik, qpos, sides) - _arm_points(ik, recorded, sides), axis=1)


def _reference_ik(case: dict, standing, **overrides) -> tuple[ArmIK, np.ndarray]:
    """The IK and seed state of a recorded case (the same scene, seed and configuration)."""
    cfg = ArmIKConfig(**{**case["config"], **overrides})
    if case["scene"] == "standing":
        model, names, data = standing
        return ArmIK(model, names, cfg), data.qpos
    model, scene, data = at_table(case["table"])
    return ArmIK(model, scene.robot, cfg, mocap_source=data), data.qpos


def test_reachable_targets_keep_their_recorded_solutions(standing):
    """Every recorded target the previous solver reached within 1 cm (87 of them: the grid above, palm
    down, both palms, with the waist, and the grasp experts' settings at every table) is reached
    within 1 cm again, with the palm, elbow and wrist within 1 cm of where that solution put them."""
    cases = [c for c in REFERENCE if "targets" in c and max(c["position_error"].values()) < 0.01]
    assert len(cases) == 87
    worst = 0.0
    for case in cases:
        ik, seed = _reference_ik(case, standing)
        targets = [PalmTarget(s, tuple(p), None if o is None else tuple(o)) for s, p, o in case["targets"]]
        result = ik.solve(seed, targets)
        sides = [t.side for t in targets]
        assert result.reachable and max(result.position_error.values()) < 0.01, (case["targets"], result)
        recorded = ik.apply(seed, IKResult(case["joint_targets"], {}, {}, 0))
        moved = _displacement(ik, ik.apply(seed, result), recorded, sides)
        worst = max(worst, float(moved.max()))
        assert moved.max() < 0.01, (case["scene"], case["table"], case["targets"], moved)
    print(f"worst arm point displacement from the recorded solutions: {worst * 1e3:.2f} mm")


@pytest.mark.parametrize("avoid_tables", [False, True], ids=["plain", "table_avoidance"])
def test_scripted_reach_descend_lift_keeps_its_recorded_solutions(standing, avoid_tables):
    """The grasp experts' way of moving (Cartesian steps of <= 1 cm, each solve seeded with the last
    solution), at every table: every tick's arm posture within 1 cm of the recorded one, with and
    without table avoidance (the descent stops 6 cm above the top, outside the 2 cm margin)."""
    for case in (c for c in REFERENCE if "trajectory" in c):
        overrides = {"obstacle_geoms": table_tops(operating_room()[1])} if avoid_tables else {}
        ik, q = _reference_ik(case, standing, **overrides)
        q = q.copy()
        for tick in case["trajectory"]:
            position, orientation = tick["target"]
            result = ik.solve(q, [PalmTarget("right", tuple(position), tuple(orientation))])
            recorded = ik.apply(q, IKResult(tick["joint_targets"], {}, {}, 0))
            q = ik.apply(q, result)
            moved = _displacement(ik, q, recorded, ["right"])
            assert result.reachable and moved.max() < 0.01, (case["table"], tick["target"], moved)


# --- best effort on unreachable targets: deterministic, settling, continuous ---------------------
UNREACHABLE = [(1.0, -0.2, 0.1), (0.6, -0.2, 0.1), (0.2, -0.6, 0.0), (0.3, -0.2, -0.4)]


def _arm_angles(result: IKResult) -> np.ndarray:
    return np.array(list(result.joint_targets.values()))


def test_the_same_inputs_give_the_same_output(standing):
    model, names, data = standing
    ik = ArmIK(model, names)
    target = [PalmTarget("right", UNREACHABLE[1])]
    first = ik.solve(data.qpos, target)
    ik.solve(data.qpos, [PalmTarget("right", (0.3, -0.15, 0.1))])  # solver state in between
    ik.solve(data.qpos, [PalmTarget("left", UNREACHABLE[0])])
    again = ik.solve(data.qpos, target)
    assert again.joint_targets == first.joint_targets and again.position_error == first.position_error


@pytest.mark.parametrize("position", UNREACHABLE)
def test_holding_an_unreachable_target_settles_on_one_posture(standing, position):
    """Teleop holding a key toward a point out of reach: each solve seeded with the last answer. The
    residual never grows, the posture stops moving after one or two solves and stays (the previous
    solver flipped between two postures 0.6 rad apart on every call for three of these targets)."""
    model, names, data = standing
    ik = ArmIK(model, names)
    q = data.qpos.copy()
    errors, changes, previous = [], [], None
    for _ in range(8):
        result = ik.solve(q, [PalmTarget("right", position)])
        assert result.unreachable == ("right",)
        angles = _arm_angles(result)
        if previous is not None:
            changes.append(float(np.abs(angles - previous).max()))
        errors.append(result.position_error["right"])
        previous, q = angles, ik.apply(q, result)
    assert all(b <= a + 1e-9 for a, b in itertools.pairwise(errors)), errors
    assert max(changes[2:]) < 1e-9, changes


def test_moving_an_unreachable_target_slightly_moves_the_posture_slightly(standing):
    """A target swept 5 mm per solve along a line out of reach (0.6 m ahead), each solve seeded with
    the last answer: the palm, elbow and wrist each move less than 1 cm per solve (the previous
    solver's palm jumped 9 cm, a joint 1.5 rad, on this sweep)."""
    model, names, data = standing
    ik = ArmIK(model, names)
    q = data.qpos.copy()
    for _ in range(4):  # settle on the first point (see the test above)
        q = ik.apply(q, ik.solve(q, [PalmTarget("right", (0.6, -0.1, 0.1))]))
    moves = []
    for y in np.arange(-0.105, -0.3, -0.005):
        result = ik.solve(q, [PalmTarget("right", (0.6, float(y), 0.1))])
        assert result.unreachable == ("right",)
        moves.append(float(_displacement(ik, ik.apply(q, result), q, ["right"]).max()))
        q = ik.apply(q, result)
    assert max(moves) < 0.01, max(moves)


# --- table avoidance on the real scene, every table --------------------------------------------
# (x, y, z - top) in the robot frame (m) and the palm orientation: 8 and 3 cm below the top.
BELOW_TOP = [(p, o) for p in ((0.35, -0.15, -0.08), (0.3, -0.1, -0.03)) for o in (None, PALM_DOWN_WRIST)]


def _clearance_at(ik: ArmIK, seed: np.ndarray, result: IKResult, top: str, sides=("right",)) -> float:
    data = mujoco.MjData(ik.model)
    data.qpos[:] = ik.apply(seed, result)
    data.mocap_pos[:], data.mocap_quat[:] = ik.mocap_source.mocap_pos, ik.mocap_source.mocap_quat
    mujoco.mj_kinematics(ik.model, data)
    return forearm_and_hand_clearance(ik.model, data, top, sides)


@pytest.mark.parametrize("table", TABLES)
def test_the_hand_stays_above_every_table_top(table):
    """Palm targets 3 and 8 cm below the top (position only, and palm down): reported unreachable, and
    the forearm and hand keep the 2 cm margin from the top (within 1 mm); without table avoidance
    the same targets put the hand 1.4-2.8 cm inside the top, so the check has teeth."""
    model, scene, data = at_table(table)
    top, z = scene.tables[table].top_geom, top_height(scene, table)
    plain = ArmIK(model, scene.robot, mocap_source=data)
    avoiding = ArmIK(model, scene.robot, ArmIKConfig(obstacle_geoms=table_tops(scene)), mocap_source=data)
    for (x, y, dz), orientation in BELOW_TOP:
        target = [PalmTarget("right", (x, y, z + dz), orientation)]
        assert _clearance_at(plain, data.qpos, plain.solve(data.qpos, target), top) < 0.0
        result = avoiding.solve(data.qpos, target)
        assert result.unreachable == ("right",)
        clearance = _clearance_at(avoiding, data.qpos, result, top)
        assert clearance > 0.02 - 1e-3, (table, target, clearance)
        assert result.clearance == pytest.approx(clearance, abs=1e-6)
    with pytest.raises(UnreachableTarget, match="right_hand_grasp_site unreachable"):
        avoiding.solve(data.qpos, target, strict=True)


@pytest.mark.parametrize("table", TABLES)
def test_table_avoidance_still_reaches_targets_above_the_top(table):
    model, scene, data = at_table(table)
    top, z = scene.tables[table].top_geom, top_height(scene, table)
    ik = ArmIK(model, scene.robot, ArmIKConfig(obstacle_geoms=table_tops(scene)), mocap_source=data)
    for position in ((0.35, -0.15, z + 0.1), (0.4, -0.2, z + 0.06)):
        result = ik.solve(data.qpos, [PalmTarget("right", position, PALM_DOWN_WRIST)])
        assert result.reachable and result.position_error["right"] < 0.01
        assert _clearance_at(ik, data.qpos, result, top) > 0.02 - 1e-3


def test_table_avoidance_with_the_waist_keeps_both_hands_above_the_top():
    """With the waist free the other arm moves too: its hand must keep the margin as well."""
    model, scene, data = at_table("sterile_table")
    top, z = scene.tables["sterile_table"].top_geom, top_height(scene, "sterile_table")
    cfg = ArmIKConfig(use_waist=True, obstacle_geoms=table_tops(scene))
    ik = ArmIK(model, scene.robot, cfg, mocap_source=data)
    targets = [PalmTarget("right", (0.45, -0.15, z - 0.08)), PalmTarget("left", (0.35, 0.15, z + 0.05))]
    result = ik.solve(data.qpos, targets)
    assert "right" in result.unreachable and "waist_pitch_joint" in result.joint_targets
    assert _clearance_at(ik, data.qpos, result, top, ("left", "right")) > 0.02 - 1e-3
