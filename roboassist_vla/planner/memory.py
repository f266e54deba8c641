"""Task memory M_t: the assistance requirements (in the required delivery order) and their status.

Requirements come from two sources: workflow needs anticipated from the observed and predicted
process state (``anticipated=True``) and explicit surgeon requests. Instruction updates reorder,
cancel or add requirements; delivered requirements stay in the list as records.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from roboassist_vla.planner.vocabulary import STERILE_TABLE
from roboassist_vla.planner.workflow_knowledge import DeliveryMode, NeedSpec


@dataclass(frozen=True, slots=True)
class Requirement:
    req_id: str
    obj: str
    mode: DeliveryMode
    gated_by: tuple[str, ...]
    stage_index: int
    anticipated: bool = True
    source: str = STERILE_TABLE

    @property
    def key(self) -> tuple[str, ...]:
        """What a task generated for this requirement depends on (object, mode, gates)."""
        return (self.obj, self.mode.value, *self.gated_by)

    @classmethod
    def from_need(cls, need: NeedSpec) -> Requirement:
        return cls(need.need_id, need.obj, need.mode, need.gated_by, need.stage_index, True, need.source)

    def to_json(self) -> dict[str, object]:
        return {
            "id": self.req_id,
            "object": self.obj,
            "mode": self.mode.value,
            "gated_by": list(self.gated_by),
        }


@dataclass(frozen=True, slots=True)
class OrderUpdate:
    """The listed objects must be delivered in this relative order (a request-order update)."""

    order: tuple[str, ...]
    time: float


@dataclass(frozen=True, slots=True)
class CancelRequest:
    obj: str
    time: float


@dataclass(frozen=True, slots=True)
class AddRequest:
    obj: str
    mode: DeliveryMode
    gated_by: tuple[str, ...]
    time: float


RequestUpdate = OrderUpdate | CancelRequest | AddRequest


@dataclass(frozen=True, slots=True)
class TaskMemory:
    requirements: tuple[Requirement, ...] = ()
    delivered: frozenset[str] = frozenset()
    canceled: frozenset[str] = frozenset()
    #: Index of the stage the surgeon is in, and since when (observed, not predicted).
    stage_index: int = 0
    stage_since: float = 0.0

    def requirement(self, req_id: str) -> Requirement | None:
        return next((r for r in self.requirements if r.req_id == req_id), None)

    def by_object(self, obj: str) -> Requirement | None:
        return next((r for r in self.requirements if r.obj == obj and r.req_id not in self.canceled), None)

    @property
    def open(self) -> tuple[Requirement, ...]:
        """Q: requirements still to deliver, in the required order."""
        return tuple(
            r for r in self.requirements if r.req_id not in self.delivered and r.req_id not in self.canceled
        )

    def with_requirement(self, req: Requirement) -> TaskMemory:
        return replace(self, requirements=(*self.requirements, req))

    def mark_delivered(self, req_id: str) -> TaskMemory:
        return replace(self, delivered=self.delivered | {req_id})

    def apply(self, update: RequestUpdate) -> TaskMemory:
        """M after an instruction update; unknown objects in an update are ignored."""
        if isinstance(update, CancelRequest):
            req = self.by_object(update.obj)
            if req is None or req.req_id in self.delivered:
                return self  # a delivery that already happened cannot be canceled
            return replace(self, canceled=self.canceled | {req.req_id})
        if isinstance(update, AddRequest):
            if self.by_object(update.obj) is not None:
                return self
            stage = max((r.stage_index for r in self.requirements), default=0)
            req = Requirement(f"request.{update.obj}", update.obj, update.mode, update.gated_by, stage, False)
            return self.with_requirement(req)
        listed = [self.by_object(o) for o in update.order]
        moving = [r for r in listed if r is not None and r.req_id not in self.delivered]
        ids = {r.req_id for r in moving}
        slots = [i for i, r in enumerate(self.requirements) if r.req_id in ids]
        reqs = list(self.requirements)
        for slot, req in zip(slots, moving, strict=True):
            reqs[slot] = replace(req, anticipated=False)
        return replace(self, requirements=tuple(reqs))
