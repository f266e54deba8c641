"""The G1's stock passive rubber hand, as shipped in the MJCF: no actuators.

Kept as a hand choice for locomotion-only work and as the reference the Inspire hand replaces.
"""

from __future__ import annotations

import mujoco

from roboassist_vla.sim.hands.base import HandModel, Side


def add_rubber_hand(spec: mujoco.MjSpec, wrist: mujoco.MjsBody, side: Side) -> HandModel:
    """The rubber hand is already part of the stock model; only report its names."""
    del spec, wrist  # nothing to add
    return HandModel(
        side=side,
        actuators=(),
        joints=(),
        palm_site=f"{side}_palm",
        fingertip_sites=(),
        geoms=(f"{side}_hand_collision",),
    )
