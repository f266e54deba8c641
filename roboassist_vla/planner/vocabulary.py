"""The symbolic vocabulary shared by the planner, the workflow file and the symbolic simulator.

Objects are the paper's evaluated object set; places are the three tables of the setup
(operating, handover, sterile) plus a standby pose. Objects rest on *sites*: the sterile table
(unbounded storage) or one of the handover-table slots, which are a bounded resource.
"""

from __future__ import annotations

from typing import Final

OBJECTS: Final[tuple[str, ...]] = (
    "bottle",
    "blue_capped_cup",
    "surgical_instrument",
    "syringe",
    "gauze",
    "surgical_drape",
    "aluminum_box",
)

STERILE_TABLE: Final = "sterile_table"
HANDOVER_TABLE: Final = "handover_table"
OPERATING_TABLE: Final = "operating_table"
STANDBY: Final = "standby"

#: Places the robot base can be at (targets of ``navigate``).
LOCATIONS: Final[tuple[str, ...]] = (STERILE_TABLE, HANDOVER_TABLE, OPERATING_TABLE, STANDBY)

HANDS: Final[tuple[str, ...]] = ("right", "left")

HANDOVER_SLOTS: Final[tuple[str, ...]] = tuple(f"{HANDOVER_TABLE}/slot_{k}" for k in range(3))

#: Places an object can rest on. Slots hold one object each; the sterile table holds any number.
SITES: Final[tuple[str, ...]] = (STERILE_TABLE, *HANDOVER_SLOTS)


def site_location(site: str) -> str:
    """Robot location from which ``site`` is reachable (``handover_table/slot_1`` → ``handover_table``)."""
    return site.split("/", 1)[0]


def is_slot(site: str) -> bool:
    """True for bounded single-object sites (the handover-table slots)."""
    return site in HANDOVER_SLOTS


def grasp_skill(obj: str) -> str:
    """Name of the object-specific grasp skill (one grasp expert per object class)."""
    return f"grasp_{obj}"
