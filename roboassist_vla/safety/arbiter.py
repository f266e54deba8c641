"""Safety arbitration: every motion command passes one :class:`SafetyArbiter` on its way to the controller.

Authority L3 > L2 > L1, applied in that order each tick:

1. L3 — ``supervisor.latched``: the command is rejected and replaced by :data:`HOLD` (damped
   hold, zero velocity). Nothing below can change that output.
2. L2 — a command flagged ``handover_nominal`` while the handover decision is not NOMINAL: the
   nominal arm/hand motion is replaced by the decision's avoidance (or hold) end-effector velocity,
   with zero base velocity. Commands not flagged as nominal handover motion are not L2's to change.
3. L1 — the base velocity that is left is regulated, v_cmd = α(d)·v (0 for d ≤ 0); L1 only ever
   scales the base velocity by α ∈ [0, 1] and never touches arm, hand or hold fields, so it cannot
   undo a higher layer.

Each layer that changes the command adds an :class:`Intervention` (timestamp, layer, reason,
command before and after) to the arbiter's :class:`InterventionLog`; the log answers response-time
queries (hazard trigger → first protective response of a layer).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import IntEnum
from typing import NamedTuple

from roboassist_vla.safety.command import HOLD, ZERO_BASE, MotionCommand
from roboassist_vla.safety.exceptions import InvalidSignalError
from roboassist_vla.safety.handover_regulator import HandoverDecision
from roboassist_vla.safety.navigation_regulator import NavigationRegulator
from roboassist_vla.safety.runtime_supervisor import SupervisorStatus


class Layer(IntEnum):
    """Safety layers; a larger value has more authority."""

    L1_NAVIGATION = 1
    L2_INTERACTION = 2
    L3_SUPERVISOR = 3


class Intervention(NamedTuple):
    """One change a layer made to one command (typed record for Rerun and response-time analysis).

    Records here are immutable named tuples: a frozen dataclass costs ~3 µs more per record, and
    these are built on every tick a layer intervenes.
    """

    timestamp_s: float
    layer: Layer
    reason: str
    before: MotionCommand
    after: MotionCommand


@dataclass
class InterventionLog:
    """Append-only record of every intervention, in arbitration order."""

    records: list[Intervention] = field(default_factory=list)

    def first(self, layer: Layer, since_s: float) -> Intervention | None:
        """The earliest intervention of ``layer`` at or after ``since_s`` (s)."""
        return next((r for r in self.records if r.layer is layer and r.timestamp_s >= since_s), None)

    def response_time_s(self, trigger_s: float, layer: Layer) -> float | None:
        """Hazard trigger → first protective response of ``layer`` (s); None if it never responded."""
        record = self.first(layer, trigger_s)
        return None if record is None else record.timestamp_s - trigger_s


class ArbiterResult(NamedTuple):
    """The command to execute this tick, whether the request was accepted, and what was changed."""

    command: MotionCommand
    accepted: bool
    terminate_skill: bool
    interventions: tuple[Intervention, ...]


class SafetyArbiter:
    """Applies L3 > L2 > L1 to each motion command; see the module docstring."""

    def __init__(self, navigation: NavigationRegulator, log: InterventionLog | None = None) -> None:
        self.navigation = navigation
        self.log = log if log is not None else InterventionLog()

    def arbitrate(
        self,
        now_s: float,
        command: MotionCommand,
        supervisor: SupervisorStatus,
        handover: HandoverDecision | None,
        clearance_m: float,
    ) -> ArbiterResult:
        """Arbitrate ``command`` at time ``now_s`` (s) given this tick's layer outputs.

        ``handover`` is the L2 decision while a handover runs, else None; a nominal handover command
        without an L2 decision raises :class:`InvalidSignalError` (unmonitored handover motion is a
        wiring error, not something to let through). ``clearance_m`` is d from
        :meth:`~roboassist_vla.safety.clearance.ProtectedRegion.clearance`.
        """
        if supervisor.latched:
            stop = Intervention(now_s, Layer.L3_SUPERVISOR, supervisor.reason or "latched", command, HOLD)
            return self._finish(HOLD, False, supervisor.terminate_skill, (stop,))
        records: list[Intervention] = []
        current = command
        if command.handover_nominal:
            if handover is None:
                raise InvalidSignalError("handover", "nominal handover motion without an L2 decision")
            if not handover.allows_nominal:
                current = MotionCommand(base=ZERO_BASE, ee_velocity=handover.ee_velocity)
                records.append(Intervention(now_s, Layer.L2_INTERACTION, handover.reason, command, current))
        nav = self.navigation.regulate(current.base, clearance_m)
        if nav.command != current.base:
            regulated = current.with_base(nav.command)
            records.append(Intervention(now_s, Layer.L1_NAVIGATION, nav.reason, current, regulated))
            current = regulated
        return self._finish(current, True, False, tuple(records))

    def _finish(
        self, command: MotionCommand, accepted: bool, terminate: bool, records: tuple[Intervention, ...]
    ) -> ArbiterResult:
        self.log.records.extend(records)
        return ArbiterResult(command, accepted, terminate, records)
