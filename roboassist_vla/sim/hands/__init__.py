"""Hand models for the G1, chosen by name in :class:`roboassist_vla.sim.robot.G1Config`."""

from roboassist_vla.sim.hands.base import HandBuilder, HandModel, Side
from roboassist_vla.sim.hands.inspire import add_inspire_hand
from roboassist_vla.sim.hands.rubber import add_rubber_hand

HAND_BUILDERS: dict[str, HandBuilder] = {
    "inspire": add_inspire_hand,
    "rubber": add_rubber_hand,
}

__all__ = ["HAND_BUILDERS", "HandBuilder", "HandModel", "Side", "add_inspire_hand", "add_rubber_hand"]
