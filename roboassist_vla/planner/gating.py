"""Gating map φ_t(j) ⊆ U and gate satisfaction g_j.

    g_j(U_{t+1}) = ⋀_{i ∈ φ_t(j)} τ_i(U_{t+1}),   g_j = 1 when φ_t(j) = ∅ (preparatory task).

Each entry also stores, per gating node, the node's revocation count when the gate was created.
A node revoked after that (contradictory evidence) invalidates the dependent task, which is
how "contradictory evidence invalidates the dependent robot tasks" becomes checkable from the
state alone, without remembering events.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

from roboassist_vla.planner.human_track import HumanTrack


@dataclass(frozen=True, slots=True)
class Gate:
    """φ(j) for one task: gating node ids with the revocation count each had at gating time."""

    nodes: tuple[tuple[str, int], ...] = ()

    @property
    def node_ids(self) -> frozenset[str]:
        return frozenset(n for n, _ in self.nodes)

    def satisfied(self, track: HumanTrack) -> bool:
        return all(track.tau(n) for n, _ in self.nodes)

    def invalidated_by(self, track: HumanTrack) -> tuple[str, ...]:
        """Gating nodes revoked since the gate was created (or no longer in U)."""
        out = []
        for node_id, epoch in self.nodes:
            node = track.get(node_id)
            if node is None or node.revocations > epoch:
                out.append(node_id)
        return tuple(out)


@dataclass(frozen=True)
class GatingMap:
    """φ_t: task id → Gate; tasks absent from the map are ungated."""

    entries: tuple[tuple[str, Gate], ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "_index", dict(self.entries))

    def gate(self, task_id: str) -> Gate:
        return self._index.get(task_id, Gate())  # type: ignore[attr-defined]

    def phi(self, task_id: str) -> frozenset[str]:
        """φ(j) as a set of node ids."""
        return self.gate(task_id).node_ids

    def g(self, task_id: str, track: HumanTrack) -> bool:
        """g_j(U)."""
        return self.gate(task_id).satisfied(track)

    def restricted_to(self, task_ids: Iterable[str]) -> GatingMap:
        keep = set(task_ids)
        return GatingMap(tuple((t, g) for t, g in self.entries if t in keep))

    def extended(self, gates: Mapping[str, Gate]) -> GatingMap:
        return GatingMap(self.entries + tuple((t, g) for t, g in gates.items() if g.nodes))


def make_gate(node_ids: Iterable[str], track: HumanTrack) -> Gate:
    """Gate over ``node_ids`` stamped with each node's current revocation count."""
    nodes = []
    for node_id in node_ids:
        node = track.get(node_id)
        nodes.append((node_id, node.revocations if node is not None else 0))
    return Gate(tuple(nodes))
