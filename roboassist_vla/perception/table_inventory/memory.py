"""The object memory M_t: each object's last known place and availability.

An entry changes only on evidence:

- **seen** (:meth:`ObjectMemory.observe`): a detection of the class puts the object on the detected
  table/slot at the detected position (one object per class, as in the scenes), unless the object is
  held or delivered (a held object over a table is in the hand, not on it);
- **not seen where it should be**: an object remembered on a table whose place a camera views clearly
  (``in_view``: in the frame, unoccluded, fine enough pixels) but that no detection shows there for
  :data:`MISSING_AFTER` updates in a row becomes ``missing`` (its place unknown);
- **moved by a skill**: :meth:`grasped` (the hand holds it: off every table), :meth:`released`
  (let go: on the table/slot under the hand that held it, until a camera sees it elsewhere, or
  ``missing`` when no table was under the hand), :meth:`delivered` (taken by the surgeon: gone).

An object out of every view keeps its remembered place. Pure Python over numpy; times are the
simulation clock (s), positions world m.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, replace
from enum import StrEnum

import numpy as np

from roboassist_vla.perception.table_inventory.inventory import Detection

MISSING_AFTER = 3


class Availability(StrEnum):
    """Where an object is, as far as the robot knows."""

    ON_TABLE = "on_table"
    HELD = "held"
    DELIVERED = "delivered"
    MISSING = "missing"


@dataclass(frozen=True)
class Remembered:
    """One object's entry: availability, site (table or slot; None unless on a table), position (3,)
    m where it was last seen or put, when that was (s), how the entry was last changed, and the
    updates in a row its place was in clear view without it."""

    object_class: str
    availability: Availability
    site: str | None
    position: np.ndarray | None
    since: float
    source: str
    unseen: int = 0


class ObjectMemory:
    """M_t over the object classes seen or moved so far (see the module docstring)."""

    def __init__(self, missing_after: int = MISSING_AFTER) -> None:
        self.missing_after = missing_after
        self.entries: dict[str, Remembered] = {}

    def site_of(self, obj: str) -> str | None:
        """The table or slot ``obj`` is remembered on (None: held, delivered, missing or never seen)."""
        entry = self.entries.get(obj)
        return entry.site if entry is not None and entry.availability is Availability.ON_TABLE else None

    def availability(self, obj: str) -> Availability | None:
        entry = self.entries.get(obj)
        return entry.availability if entry is not None else None

    def observe(
        self,
        time: float,
        detections: Iterable[Detection],
        in_view: Callable[[np.ndarray], bool] | None = None,
    ) -> None:
        """One inventory update's ``detections``; ``in_view(position)``: whether a camera viewed a
        remembered place clearly this update (None: no negative evidence)."""
        seen = {}
        for det in detections:
            if det.object_class not in seen or det.confidence > seen[det.object_class].confidence:
                seen[det.object_class] = det
        for obj, det in seen.items():
            entry = self.entries.get(obj)
            if entry is not None and entry.availability in (Availability.HELD, Availability.DELIVERED):
                continue
            self.entries[obj] = Remembered(
                obj, Availability.ON_TABLE, det.site, det.position.copy(), time, "seen"
            )
        if in_view is None:
            return
        for obj, entry in list(self.entries.items()):
            if obj in seen or entry.availability is not Availability.ON_TABLE or entry.position is None:
                continue
            if not in_view(entry.position):
                continue
            unseen = entry.unseen + 1
            if unseen >= self.missing_after:
                self.entries[obj] = replace(
                    entry, availability=Availability.MISSING, site=None, unseen=unseen, since=time,
                    source="not seen in view",
                )  # fmt: skip
            else:
                self.entries[obj] = replace(entry, unseen=unseen)

    def grasped(self, obj: str, time: float) -> None:
        """A hand holds ``obj`` (the proprioceptive grasp check): it is on no table."""
        self.entries[obj] = Remembered(obj, Availability.HELD, None, None, time, "grasped")

    def released(self, obj: str, time: float, site: str | None, position: np.ndarray | None) -> None:
        """The hand holding ``obj`` let go of it over ``site`` at ``position`` (None: over no table)."""
        if site is None:
            self.entries[obj] = Remembered(
                obj, Availability.MISSING, None, position, time, "released off a table"
            )
        else:
            self.entries[obj] = Remembered(obj, Availability.ON_TABLE, site, position, time, "released")

    def delivered(self, obj: str, time: float) -> None:
        """The surgeon took ``obj``: it is no longer available to the robot."""
        self.entries[obj] = Remembered(obj, Availability.DELIVERED, None, None, time, "delivered")
