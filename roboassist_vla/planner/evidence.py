"""Evidence events from perception and their interpretation into records for U_t.

Three event kinds reach the agent: a voice utterance (free text from speech recognition), a
visual event (a detector label with polarity), and an explicit human confirmation. Voice text is
matched against the workflow's phrase lexicon (contradiction phrases first, so "disinfection is
not done" never reads as "disinfection is done"); an utterance that matches nothing yields no
record, so missing or unintelligible evidence leaves nodes unconfirmed.
"""

from __future__ import annotations

from dataclasses import dataclass

from roboassist_vla.planner.human_track import Channel, EvidenceDelta, EvidenceRecord, HumanTrack
from roboassist_vla.planner.workflow_knowledge import Procedure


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


def interpret(event: EvidenceEvent, procedure: Procedure) -> tuple[EvidenceRecord, ...]:
    """Evidence records an event supports, using the procedure's lexicon."""
    if isinstance(event, ExplicitConfirmation):
        return (EvidenceRecord(event.node_id, event.channel, event.affirms, event.time, explicit=True),)
    if isinstance(event, VisualEvent):
        return tuple(
            EvidenceRecord(n.node_id, Channel.VISUAL, event.affirms, event.time, text=event.label)
            for n in procedure.nodes
            if n.visual_event == event.label
        )
    text = event.text.lower()
    records = []
    for n in procedure.nodes:
        if any(p in text for p in n.voice_contradict):
            records.append(EvidenceRecord(n.node_id, Channel.VOICE, False, event.time, text=event.text))
        elif any(p in text for p in n.voice_confirm):
            records.append(EvidenceRecord(n.node_id, Channel.VOICE, True, event.time, text=event.text))
    return tuple(records)


def apply_evidence(
    track: HumanTrack, events: tuple[EvidenceEvent, ...], procedure: Procedure
) -> tuple[HumanTrack, EvidenceDelta]:
    """U after the events, and which nodes became confirmed or were revoked."""
    delta = EvidenceDelta()
    for event in events:
        for record in interpret(event, procedure):
            track, d = track.record(procedure.node_template(record.event), record)
            delta = delta | d
    return track, delta
