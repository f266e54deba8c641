"""The surgeon: Ω_op's signed distance, the handover zone, motions and the contact readout."""

import math

import mujoco
import numpy as np
import pytest

from roboassist_vla.sim.exceptions import ConfigError
from roboassist_vla.sim.scene import Disc, OrientedBox, ProtectedRegion, Station, Surgeon, set_base_pose
from roboassist_vla.sim.scene.regions import inside, signed_distances
from roboassist_vla.sim.scene.surgeon import WORKING, handover_script, unexpected_script, workflow_script


@pytest.fixture
def surgeon(room):
    model, info = room
    return Surgeon(model, info.surgeon, info.config.surgeon, info.tables["operating_table"].config)


def test_region_helpers_evaluate_safety_shapes_on_point_arrays():
    """The shapes are the safety layer's (tested there); the helpers vectorise them over points."""
    rect = OrientedBox(np.array([0.0, 0.0]), np.array([1.0, 0.5]))
    points = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [1.0 + 3.0, 0.5 + 4.0], [0.5, 0.25]])
    np.testing.assert_allclose(signed_distances(rect, points), [-0.5, 0.0, 1.0, 5.0, -0.25])
    region = ProtectedRegion((rect, Disc(np.array([3.0, 0.0]), 0.5)))
    np.testing.assert_allclose(signed_distances(region, np.array([[2.0, 0.0], [3.0, 0.0], [0.0, 2.5]])),
                               [0.5, -0.5, 2.0])  # fmt: skip
    assert signed_distances(region, np.zeros((2, 4, 3))).shape == (2, 4)
    assert not inside(region, np.array([2.0, 0.0, 1.0]))  # z is ignored
    assert inside(rect, np.array([1.0, 0.0]))  # the boundary counts as inside (L1 stops there)


def test_omega_op_covers_table_and_surgeon_and_is_positive_outside(surgeon, room):
    _, info = room
    omega = surgeon.protected_region()
    table = info.tables["operating_table"].config
    margin = info.config.surgeon.omega_margin
    assert omega.clearance(np.array(table.center)) == pytest.approx(-(table.width / 2 + margin))
    assert omega.clearance(surgeon.xy) < 0
    on_edge = np.array(table.center) + np.array([table.length / 2 + margin, 0.0])
    assert omega.clearance(on_edge) == pytest.approx(0.0, abs=1e-9)
    for name in ("sterile_table", "handover_table"):  # the robot's other stations are well outside
        assert omega.clearance(np.array(info.tables[name].config.center)) > 1.5
    far = np.array(table.center) + np.array(
        [0.0, table.width / 2 + margin + 1.0]
    )  # 1 m beyond the table's far side
    assert omega.clearance(far) == pytest.approx(1.0)


def test_handover_zone_holds_the_extended_hand_and_is_reached_through_the_corridor(surgeon, fresh_data, room):
    model, _ = room
    zone = surgeon.handover_zone()
    script = handover_script(surgeon.cfg.handover_turn)
    surgeon.apply(fresh_data, script.pose_at(0.0))
    mujoco.mj_forward(model, fresh_data)
    working_hand = surgeon.hand_poses(fresh_data)["right"][0]
    assert not zone.contains(working_hand)
    surgeon.apply(fresh_data, script.pose_at(10.0))
    mujoco.mj_forward(model, fresh_data)
    hand, _ = surgeon.hand_poses(fresh_data)["right"]
    assert zone.contains(hand)
    assert 0.95 < hand[2] < 1.3  # a receiving hand at about waist height
    _, normal = surgeon.palm_pose(script.pose_at(10.0))
    assert normal[2] > 0.95  # palm up
    assert inside(zone.corridor, hand)
    assert script.phase_at(10.0) == "receiving" and script.phase_at(0.0) == "working"


@pytest.mark.parametrize("kind", ["reach_into_path", "sudden_arm_motion"])
def test_unexpected_motions_move_the_hand_fast(surgeon, kind):
    script = unexpected_script(kind, start=1.0)
    before, _ = surgeon.palm_pose(script.pose_at(1.0))
    peak = max(
        np.linalg.norm(surgeon.palm_pose(script.pose_at(t))[0] - before) for t in np.arange(1.0, 3.0, 0.05)
    )
    assert peak > 0.3
    assert script.phase_at(1.1) == kind
    after, _ = surgeon.palm_pose(script.pose_at(10.0))
    assert np.linalg.norm(after - surgeon.palm_pose(WORKING)[0]) < 0.1  # back to work


def test_working_hands_keep_moving(surgeon):
    script = handover_script(surgeon.cfg.handover_turn, start=5.0)
    positions = [surgeon.palm_pose(script.pose_at(t))[0] for t in (0.0, 0.3, 0.6)]
    assert max(np.linalg.norm(p - positions[0]) for p in positions) > 0.005


def test_workflow_script_follows_the_procedure_stages():
    procedure = {"stages": [
        {"duration_s": [10.0, 10.0], "needs": [{"object": "bottle", "mode": "handover"}]},
        {"duration_s": [5.0, 5.0], "needs": [{"object": "gauze", "mode": "place"}]},
    ]}  # fmt: skip
    script = workflow_script(procedure, np.random.default_rng(0), turn=-2.0, handover_hold=4.0)
    assert script.phase_at(5.0) == "working"
    assert script.phase_at(13.0) == "receiving"
    assert script.phase_at(16.0) == "working"
    assert script.duration == pytest.approx(10.0 + 3.2 + 4.0 + 5.0)


def test_contact_force_reads_out_when_the_robot_touches_the_surgeon(surgeon, room):
    model, info = room
    data = mujoco.MjData(model)
    surgeon.apply(data, WORKING)
    robot_geoms = np.array([model.geom(g).id for g in info.robot_geoms])
    set_base_pose(model, data, Station(-1.0, -1.0, 0.0))
    mujoco.mj_forward(model, data)
    assert surgeon.contact_force(data, robot_geoms) == 0.0
    set_base_pose(model, data, Station(float(surgeon.xy[0]), float(surgeon.xy[1]) - 0.25, math.pi / 2))
    mujoco.mj_forward(model, data)
    assert surgeon.contact_force(data, robot_geoms) > 1.0


def test_bad_script_is_a_one_line_error():
    with pytest.raises(ConfigError, match=r"surgeon\.motion"):
        unexpected_script("dance")


def test_stature_stretches_the_body_with_feet_on_the_floor(surgeon, room):
    model, _ = room
    data = mujoco.MjData(model)

    def measure(change: float) -> tuple[float, float, float]:
        surgeon.set_placement(surgeon.table, change)
        surgeon.apply(data, WORKING)
        mujoco.mj_forward(model, data)
        leg = model.geom("surgeon_leg0").id
        half = model.geom_size[leg, 1]
        axis = data.geom_xmat[leg].reshape(3, 3)[:, 2]
        foot = min(data.geom_xpos[leg] - axis * half, data.geom_xpos[leg] + axis * half, key=lambda p: p[2])
        return (
            float(foot[2]),
            float(data.geom("surgeon_head").xpos[2]),
            float(surgeon.palm_pose(WORKING)[0][2]),
        )

    try:
        foot0, head0, palm0 = measure(0.0)
        foot1, head1, palm1 = measure(0.12)
    finally:
        surgeon.set_placement(surgeon.table, 0.0)  # the compiled model is shared by the module's tests
    assert foot1 == pytest.approx(foot0, abs=1e-6)  # feet stay on the floor
    assert head1 - head0 == pytest.approx(0.12 * head0 / 1.78, rel=0.05)  # lengths scale with stature
    assert palm1 > palm0  # longer arms from a higher shoulder
    leg = model.geom("surgeon_leg0").id
    assert model.geom_rbound[leg] == pytest.approx(model.geom_size[leg, 0] + model.geom_size[leg, 1])


def test_the_forearm_ends_at_the_wrist_and_a_gauze_settles_flat_in_the_hand(surgeon, room):
    # The forearm capsule once ran to the wrist: its rounded end reached 45 mm into the 100 mm palm and
    # stood 33 mm above it; a 10 x 10 cm gauze laid on the palm settled on it and the fingertips, tilted
    # 21 deg, its underside 27 mm above the palm. Now the capsule (cap included) stops at the wrist, and
    # the gauze settles flat, just above the palm (resting on the fingertips' lip and the wrist).
    model, info = room
    data = mujoco.MjData(model)
    receiving = handover_script(surgeon.cfg.handover_turn).pose_at(10.0)
    surgeon.apply(data, receiving)
    mujoco.mj_forward(model, data)
    wrist, hand = data.body("surgeon_right_hand").xpos, data.body("surgeon_right_hand").xmat.reshape(3, 3)
    forearm = model.geom("surgeon_right_forearm_geom").id
    axis = data.geom_xmat[forearm].reshape(3, 3)[:, 2]
    reach = model.geom_size[forearm, 1] + model.geom_size[forearm, 0]  # half length + the cap
    tips = [data.geom_xpos[forearm] + s * axis * reach for s in (-1.0, 1.0)]
    # Hand frame: -z runs from the wrist along the palm; nothing of the forearm lies past the wrist.
    assert min(float(hand[:, 2] @ (tip - wrist)) for tip in tips) > -1e-6

    gauze = info.objects["gauze"]
    palm, normal = surgeon.palm_pose(receiving)
    adr = model.jnt_qposadr[model.joint(gauze.joint).id]
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.column_stack([hand[:, 2], hand[:, 1], hand[:, 0]]).reshape(-1))  # z: normal
    data.qpos[adr : adr + 7] = [*(palm + normal * (gauze.cls.rest_height + 0.003)), *quat]
    for _ in range(round(0.5 / model.opt.timestep)):
        mujoco.mj_step(model, data)
    body = model.body(gauze.body).id
    assert float(data.xmat[body].reshape(3, 3)[:, 2] @ normal) > math.cos(math.radians(3.0))  # flat
    underside = float(normal @ (data.xpos[body] - palm)) - gauze.cls.rest_height
    assert abs(underside) < 0.01, underside
