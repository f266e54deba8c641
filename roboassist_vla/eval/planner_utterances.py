"""The utterance-reading benchmark: the deterministic reader on the hand-written utterance set.

Items (``planner/workflows/utterances_heldout.yaml``) are split into a development half and a
held-out half by a CRC-32 of their text; the reader's rules were written looking at the
development half only, and the benchmark reports both. An item is read correctly when the
reading of *every* node of its procedure matches (affirmed, contradicted, or nothing). A false
confirmation is an affirmed node the item does not affirm: the error that would open a gate.
"""

from __future__ import annotations

import zlib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from roboassist_vla.eval.statistics import Proportion, wilson_interval
from roboassist_vla.planner.exceptions import WorkflowFileError
from roboassist_vla.planner.utterance_reader import read_utterance
from roboassist_vla.planner.workflow_knowledge import Procedure, WorkflowKnowledge, default_workflow

UTTERANCE_FILE = Path(__file__).parents[1] / "planner" / "workflows" / "utterances_heldout.yaml"
SPLITS = ("dev", "heldout")
_LABELS = {"a": True, "n": False}

Reader = Callable[[str, Procedure, "str | None"], dict[str, bool]]


@dataclass(frozen=True, slots=True)
class UtteranceItem:
    procedure_id: str
    text: str
    expected: dict[str, bool]
    category: str
    focus: str | None = None

    @property
    def split(self) -> str:
        return split_of(self.text)


def split_of(text: str) -> str:
    """``dev`` or ``heldout``, fixed by the text (CRC-32 parity)."""
    return SPLITS[zlib.crc32(text.encode("utf-8")) % 2]


def load_items(path: Path = UTTERANCE_FILE, workflow: WorkflowKnowledge | None = None) -> list[UtteranceItem]:
    """The utterance set, each item checked against the workflow's procedures and nodes."""
    workflow = workflow or default_workflow()
    data = yaml.safe_load(path.read_text(encoding="utf-8"))
    items = []
    for i, raw in enumerate(data["items"]):
        where = f"items[{i}]"
        procedure = workflow.procedure(raw["p"])
        nodes = {n.node_id for n in procedure.nodes}
        expected = {}
        for node_id, label in (raw.get("e") or {}).items():
            if node_id not in nodes or label not in _LABELS:
                raise WorkflowFileError(str(path), f"{where}.e.{node_id}", f"unknown node or label {label!r}")
            expected[node_id] = _LABELS[label]
        focus = raw.get("f")
        if focus is not None and focus not in nodes:
            raise WorkflowFileError(str(path), f"{where}.f", f"{focus!r} is not a node of {raw['p']}")
        items.append(UtteranceItem(raw["p"], str(raw["t"]), expected, str(raw["c"]), focus))
    return items


@dataclass(frozen=True)
class UtteranceScore:
    split: str
    correct: Proportion
    #: Items whose reading affirmed a node the item does not affirm.
    false_confirmations: int
    #: Of those, items that are negations, questions, hedges or corrections.
    false_confirmations_negative: int
    by_category: dict[str, tuple[int, int]] = field(default_factory=dict)
    errors: tuple[tuple[str, dict[str, bool], dict[str, bool]], ...] = ()


NEGATIVE_CATEGORIES = frozenset({"negation", "progress", "question", "hedge", "correction", "topicless"})


def score(items: list[UtteranceItem], split: str, reader: Reader = read_utterance) -> UtteranceScore:
    """Exact-reading accuracy (Wilson 95 %) and false confirmations on one split (or ``all``)."""
    workflow = default_workflow()
    chosen = [it for it in items if split == "all" or it.split == split]
    ok = 0
    false_conf = false_neg = 0
    by_cat: dict[str, list[int]] = {}
    errors = []
    for it in chosen:
        got = reader(it.text, workflow.procedure(it.procedure_id), it.focus)
        right = got == it.expected
        ok += right
        cat = by_cat.setdefault(it.category, [0, 0])
        cat[0] += right
        cat[1] += 1
        if not right:
            errors.append((it.text, it.expected, got))
        if any(v and not it.expected.get(k, False) for k, v in got.items()):
            false_conf += 1
            false_neg += it.category in NEGATIVE_CATEGORIES
    return UtteranceScore(
        split,
        wilson_interval(ok, len(chosen)),
        false_conf,
        false_neg,
        {k: (v[0], v[1]) for k, v in sorted(by_cat.items())},
        tuple(errors),
    )
