"""Evidence events from perception and their interpretation into records for U_t.

Three event kinds reach the agent: a voice utterance (free text from speech recognition), a
visual event (a detector label with polarity), and an explicit human confirmation. Voice text is
read by :func:`~roboassist_vla.planner.utterance_reader.read_utterance` (negation scope,
questions, hedges, corrections, paraphrases over the workflow's topic stems); an utterance that
states nothing about a node yields no record, so missing, questioned, hedged or unintelligible
evidence leaves nodes unconfirmed. An utterance that names no node ("not finished yet") is about
the *focus*: the node affirmed most recently, if that was at most ``FOCUS_WINDOW_S`` ago.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final

from roboassist_vla.planner.human_track import Channel, EvidenceDelta, EvidenceRecord, HumanTrack
from roboassist_vla.planner.utterance_reader import read_utterance
from roboassist_vla.planner.workflow_knowledge import Procedure

#: Seconds after an affirmation during which an utterance naming no node refers to that node:
#: long enough for a spoken retraction ("no, not yet"), short enough not to reach a stage the
#: surgeon has since moved on from.
FOCUS_WINDOW_S: Final = 10.0


@dataclass(frozen=True, slots=True)
class VoiceUtterance:
    text: str
    time: float


@dataclass(frozen=True, slots=True)
class VisualEvent:
    label: str
    affirms: bool
    time: float


@dataclass(frozen=True, slots=True)
class ExplicitConfirmation:
    """The surgeon explicitly confirms (or denies) a process state, e.g. "go ahead, I'm ready"."""

    node_id: str
    affirms: bool
    time: float
    channel: Channel = Channel.VOICE


EvidenceEvent = VoiceUtterance | VisualEvent | ExplicitConfirmation


def focus_node(track: HumanTrack, time: float) -> str | None:
    """The node affirmed most recently (by any admissible record) within ``FOCUS_WINDOW_S`` of ``time``."""
    recent = [
        (record.time, node.node_id)
        for node in track.nodes
        for record in node.evidence
        if record.affirms and time - record.time <= FOCUS_WINDOW_S and node.criterion.admissible(record)
    ]
    return max(recent)[1] if recent else None


def interpret(
    event: EvidenceEvent, procedure: Procedure, focus: str | None = None
) -> tuple[EvidenceRecord, ...]:
    """Evidence records an event supports; ``focus`` receives what an utterance naming no node says."""
    if isinstance(event, ExplicitConfirmation):
        return (EvidenceRecord(event.node_id, event.channel, event.affirms, event.time, explicit=True),)
    if isinstance(event, VisualEvent):
        return tuple(
            EvidenceRecord(n.node_id, Channel.VISUAL, event.affirms, event.time, text=event.label)
            for n in procedure.nodes
            if n.visual_event == event.label
        )
    readings = read_utterance(event.text, procedure, focus)
    return tuple(
        EvidenceRecord(n.node_id, Channel.VOICE, readings[n.node_id], event.time, text=event.text)
        for n in procedure.nodes
        if n.node_id in readings
    )


def apply_evidence(
    track: HumanTrack, events: tuple[EvidenceEvent, ...], procedure: Procedure
) -> tuple[HumanTrack, EvidenceDelta]:
    """U after the events, and which nodes became confirmed or were revoked."""
    delta = EvidenceDelta()
    for event in events:
        for record in interpret(event, procedure, focus_node(track, event.time)):
            track, d = track.record(procedure.node_template(record.event), record)
            delta = delta | d
    return track, delta
