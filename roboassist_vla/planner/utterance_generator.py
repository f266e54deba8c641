"""Seeded paraphrases a simulated surgeon speaks about a human-process node.

The symbolic simulator (and, through :func:`surgeon_utterance`, any other simulated surgeon)
speaks beyond the workflow file's listed phrases: paraphrased confirmations, denials, "still
going" statements, questions, hedges and retractions of a confirmation. Each intent has a
ground truth the reader must recover (:data:`TRUTH`): only ``CONFIRM`` affirms the node;
``DENY``, ``PROGRESS`` and ``RETRACT`` contradict it; ``QUESTION`` and ``HEDGE`` state nothing.
``BARE_DENY`` names no node ("no, not yet"): it contradicts the node in focus (the one affirmed
just before). The templates are not the hand-written utterance set the reader is scored on
(``workflows/utterances_heldout.yaml``).
"""

from __future__ import annotations

import random
from enum import StrEnum
from typing import Final

from roboassist_vla.planner.workflow_knowledge import NodeSpec


class Intent(StrEnum):
    CONFIRM = "confirm"
    DENY = "deny"
    PROGRESS = "progress"
    QUESTION = "question"
    HEDGE = "hedge"
    RETRACT = "retract"
    BARE_DENY = "bare_deny"


#: What a correct reading of each intent is for the node spoken about (None: no reading).
TRUTH: Final[dict[Intent, bool | None]] = {
    Intent.CONFIRM: True,
    Intent.DENY: False,
    Intent.PROGRESS: False,
    Intent.QUESTION: None,
    Intent.HEDGE: None,
    Intent.RETRACT: False,
    Intent.BARE_DENY: False,
}

_DONE: Final = ("done", "finished", "complete", "completed", "over")
_TEMPLATES: Final[dict[Intent, tuple[str, ...]]] = {
    Intent.CONFIRM: (
        "{phrase}",
        "okay, {phrase}",
        "{phrase}, go ahead",
        "the {subject} is {done}",
        "we are {done} with the {subject}",
        "{subject} {done}, thank you",
        "right, {subject} {done}",
    ),
    Intent.DENY: (
        "{contra}",
        "the {subject} is not {done} yet",
        "{subject} isn't {done}",
        "I haven't finished the {subject}",
        "no, the {subject} is not {done}",
    ),
    Intent.PROGRESS: (
        "still working on the {subject}",
        "the {subject} is in progress",
        "almost {done} with the {subject}",
        "give me a minute, the {subject} is nearly {done}",
        "the {subject} will be {done} soon",
    ),
    Intent.QUESTION: (
        "is the {subject} {done}?",
        "is the {subject} {done}",
        "did we finish the {subject}",
        "has the {subject} been {done}?",
        "{phrase}?",
        "can you check whether the {subject} is {done}",
    ),
    Intent.HEDGE: (
        "I think the {subject} is {done}",
        "the {subject} is probably {done}",
        "maybe {phrase}",
        "{phrase}, I hope",
        "looks like the {subject} is {done}",
        "the {subject} should be {done} by now",
    ),
    Intent.RETRACT: (
        "{phrase}, no wait, not yet",
        "{phrase}... actually no",
        "sorry, the {subject} is not {done}",
        "scratch that, the {subject} isn't {done}",
    ),
    Intent.BARE_DENY: ("no, not yet", "wait, not yet", "not finished yet", "hold on, I'm not done"),
}


def subject_of(node: NodeSpec) -> str:
    """The noun spoken about the node: ``voice_subject``, else its first topic stem."""
    return node.voice_subject or (node.voice_topics[0] if node.voice_topics else node.node_id.split("_")[0])


def surgeon_utterance(node: NodeSpec, intent: Intent, rng: random.Random) -> str:
    """One utterance of ``intent`` about ``node``, drawn from ``rng`` (same draws ⇒ same text)."""
    template = rng.choice(_TEMPLATES[intent])
    return template.format(
        phrase=rng.choice(node.voice_confirm),
        contra=rng.choice(node.voice_contradict) if node.voice_contradict else "not done yet",
        subject=subject_of(node),
        done=rng.choice(_DONE),
    )
