"""Human process track U_t: nodes u_i = (η_i, c_i, τ_i).

η_i  what the node describes: the human state/action, its entities and the assistance it needs;
c_i  where the current estimate comes from: voice or visual evidence, or Agent inference;
τ_i  its verifiable evidence criterion, evaluated on the node's evidence records only.

τ_i(U) = 1 iff the most recent *admissible* record for node i affirms it, where a record is
admissible when it comes through one of the criterion's channels or is an explicit human
confirmation. Predictions are not evidence records at all (they only set c_i = inference), so a
prediction can create tasks but can never satisfy a gate. No admissible record ⇒ τ_i = 0 (missing
evidence leaves the node unconfirmed). An admissible contradicting record after a confirmation
sets τ_i = 0 and increments ``revocations``: tasks gated on the node since before the revocation
are invalidated (see :mod:`roboassist_vla.planner.divergence_point`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from enum import StrEnum

from roboassist_vla.planner.exceptions import UnknownHumanNode


class Channel(StrEnum):
    """Observation channel an evidence record arrived on."""

    VOICE = "voice"
    VISUAL = "visual"


class NodeSource(StrEnum):
    """c_i ∈ {voice, visual, inference}."""

    VOICE = "voice"
    VISUAL = "visual"
    INFERENCE = "inference"


@dataclass(frozen=True, slots=True)
class ProcessDescription:
    """η_i: the human state or action, associated entities, and the assistance it needs."""

    label: str
    stage: str
    entities: tuple[str, ...] = ()
    needs: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class EvidenceRecord:
    """One observation about a node's event: affirming (it happened) or contradicting it."""

    event: str
    channel: Channel
    affirms: bool
    time: float
    explicit: bool = False
    text: str = ""


@dataclass(frozen=True, slots=True)
class EvidenceCriterion:
    """τ_i: which event must be observed, and on which channels, for the node to count as confirmed."""

    event: str
    channels: frozenset[Channel]
    accepts_explicit_confirmation: bool = True

    def admissible(self, record: EvidenceRecord) -> bool:
        if record.event != self.event:
            return False
        return record.channel in self.channels or (record.explicit and self.accepts_explicit_confirmation)

    def evaluate(self, records: tuple[EvidenceRecord, ...]) -> bool:
        """τ_i on a record sequence: the latest admissible record decides; none ⇒ 0."""
        for record in reversed(records):
            if self.admissible(record):
                return record.affirms
        return False


@dataclass(frozen=True, slots=True)
class HumanNode:
    node_id: str
    eta: ProcessDescription
    source: NodeSource
    criterion: EvidenceCriterion
    evidence: tuple[EvidenceRecord, ...] = ()
    revocations: int = 0

    @property
    def confirmed(self) -> bool:
        """τ_i(U) ∈ {0, 1}."""
        return self.criterion.evaluate(self.evidence)

    def with_evidence(self, record: EvidenceRecord) -> tuple[HumanNode, bool, bool]:
        """Node after ``record``; also whether it became confirmed and whether it was revoked."""
        if not self.criterion.admissible(record):
            return replace(self, evidence=(*self.evidence, record)), False, False
        before = self.confirmed
        node = replace(self, evidence=(*self.evidence, record), source=NodeSource(record.channel.value))
        after = node.confirmed
        revoked = before and not after
        if revoked:
            node = replace(node, revocations=node.revocations + 1)
        return node, (after and not before), revoked


@dataclass(frozen=True, slots=True)
class EvidenceDelta:
    """What one batch of evidence did to U."""

    confirmed: frozenset[str] = frozenset()
    revoked: frozenset[str] = frozenset()

    def __or__(self, other: EvidenceDelta) -> EvidenceDelta:
        return EvidenceDelta(self.confirmed | other.confirmed, self.revoked | other.revoked)


@dataclass(frozen=True, slots=True)
class HumanTrack:
    """U_t as an ordered tuple of nodes; φ refers to nodes by ``node_id``."""

    nodes: tuple[HumanNode, ...] = ()

    @property
    def ids(self) -> tuple[str, ...]:
        return tuple(n.node_id for n in self.nodes)

    def get(self, node_id: str) -> HumanNode | None:
        return next((n for n in self.nodes if n.node_id == node_id), None)

    def node(self, node_id: str) -> HumanNode:
        node = self.get(node_id)
        if node is None:
            raise UnknownHumanNode(node_id, self.ids)
        return node

    def tau(self, node_id: str) -> bool:
        """τ_i(U); a node that is not (yet) in U is unconfirmed."""
        node = self.get(node_id)
        return node is not None and node.confirmed

    def with_node(self, node: HumanNode) -> HumanTrack:
        """Insert ``node``, or replace the node with the same id in place."""
        if self.get(node.node_id) is None:
            return HumanTrack((*self.nodes, node))
        return HumanTrack(tuple(node if n.node_id == node.node_id else n for n in self.nodes))

    def predict(self, node: HumanNode) -> HumanTrack:
        """Add a predicted node (c = inference) unless U already has it; evidence is never added."""
        if self.get(node.node_id) is not None:
            return self
        return self.with_node(replace(node, source=NodeSource.INFERENCE, evidence=(), revocations=0))

    def record(self, node_template: HumanNode, record: EvidenceRecord) -> tuple[HumanTrack, EvidenceDelta]:
        """Apply one evidence record to its node (created from ``node_template`` if U lacks it)."""
        current = self.get(node_template.node_id)
        if current is None:
            current = replace(
                node_template, source=NodeSource(record.channel.value), evidence=(), revocations=0
            )
        node, confirmed, revoked = current.with_evidence(record)
        delta = EvidenceDelta(
            frozenset({node.node_id}) if confirmed else frozenset(),
            frozenset({node.node_id}) if revoked else frozenset(),
        )
        return self.with_node(node), delta
