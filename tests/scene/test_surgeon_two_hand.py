"""The surgeon's two-hand receipt: both palms held out palm-up side by side inside the two-hand handover
zone, reached through its wider corridor; the one-hand receipt and zone unchanged."""

import mujoco
import numpy as np
import pytest

from roboassist_vla.sim.exceptions import ConfigError
from roboassist_vla.sim.scene import Surgeon
from roboassist_vla.sim.scene.surgeon import (
    RECEIVING_ARM,
    WORKING,
    SurgeonPose,
    handover_script,
    receiving_pose,
)


@pytest.fixture
def surgeon(room):
    model, info = room
    return Surgeon(model, info.surgeon, info.config.surgeon, info.tables["operating_table"].config)


def test_two_hands_are_held_out_palm_up_side_by_side_in_their_zone(surgeon, fresh_data, room):
    model, _ = room
    zone = surgeon.handover_zone(2)
    surgeon.apply(fresh_data, handover_script(surgeon.cfg.handover_turn, hands=2).pose_at(10.0))
    mujoco.mj_forward(model, fresh_data)
    palms = {}
    for side in ("left", "right"):
        site = fresh_data.site(surgeon.info.palm_sites[side])
        palms[side] = site.xpos.copy()
        assert zone.contains(site.xpos), side
        # The palm normal (hand +x) points up, tilted 0.15 rad toward the giver.
        assert site.xmat.reshape(3, 3)[2, 0] > np.cos(0.2), side
    gap = palms["left"] - palms["right"]
    assert abs(gap[2]) < 1e-6 and 0.13 < np.linalg.norm(gap) < 0.17  # side by side, ~15 cm apart
    np.testing.assert_allclose(zone.center, (palms["left"] + palms["right"]) / 2.0, atol=1e-9)
    # The corridor is wider than the one-hand one: the robot's hands hold the object at its ends.
    one = surgeon.handover_zone()
    assert zone.corridor.half_extents[1] > one.corridor.half_extents[1]


def test_the_one_hand_receipt_and_zone_are_unchanged(surgeon):
    turned = SurgeonPose(surgeon.cfg.handover_turn, WORKING.left, WORKING.right)
    assert receiving_pose(turned) == SurgeonPose(surgeon.cfg.handover_turn, WORKING.left, RECEIVING_ARM)
    assert handover_script(-2.0).pose_at(5.0) == handover_script(-2.0, hands=1).pose_at(5.0)
    palm, _ = surgeon.palm_pose(SurgeonPose(surgeon.cfg.handover_turn, WORKING.left, RECEIVING_ARM))
    np.testing.assert_allclose(surgeon.handover_zone().center, palm)
    with pytest.raises(ConfigError, match=r"surgeon\.hands"):
        receiving_pose(turned, 3)
