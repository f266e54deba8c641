"""Natural-language task strings of the skill datasets (LeRobot's per-episode ``task``).

Each skill has a few paraphrases; an episode's instruction is chosen by its seed, so a dataset holds
varied phrasings while the same seed always gets the same string.
"""

from __future__ import annotations

INSTRUCTIONS: dict[str, tuple[str, ...]] = {
    "grasp": (
        "pick up the {object} from the sterile table",
        "grasp the {object} on the sterile table and lift it",
        "take the {object} from the sterile table",
    ),
    "place": (
        "place the {object} in the target area of the handover table",
        "put the {object} down on the handover table",
        "set the {object} on the handover table and let go",
    ),
    "handover": (
        "hand the {object} to the surgeon",
        "give the {object} to the surgeon's open hand",
        "pass the {object} to the surgeon",
    ),
}


def object_phrase(object_class: str) -> str:
    """``blue_capped_cup`` -> ``blue capped cup``."""
    return object_class.replace("_", " ")


def instruction(skill: str, object_class: str, seed: int) -> str:
    """The task string of the episode of ``skill`` on ``object_class`` recorded with ``seed``."""
    templates = INSTRUCTIONS[skill]
    return templates[seed % len(templates)].format(object=object_phrase(object_class))
