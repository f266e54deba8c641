"""The deterministic voice-evidence reader: which nodes an utterance affirms or contradicts.

Speech is read clause by clause (clauses end at punctuation, "but", "and", "though" and at
correction markers such as "no wait", "actually", "scratch that"). A clause is *about* a node when
it names one of the node's topic stems (``voice_topics`` in the workflow file: ``disinfect``
matches "disinfection", "disinfecting", "disinfected") or an inverse stem (``voice_inverse``); a
clause about a node then

* affirms it when it states completion: a generic completion word ("done", "finished",
  "complete", "ready", "through" …), a node-specific state ("numb", "in place"), a topic in its
  past participle ("disinfected"), "no more <topic>" / "nothing left to <topic>", or a
  next-action phrase ("ready to suture", "let's irrigate": the stage before it is complete);
* contradicts it when that statement is negated ("not", "n't", "never", "incomplete" …) or the
  activity is still going on or about to end ("still", "in progress", "almost", "one more",
  "in a minute", "will be") — the negation's scope is its clause, so in "disinfection finished,
  no problems" the "no" does not reach "finished";
* yields nothing when it is a question (a trailing "?", or an auxiliary or wh-word first: "is
  the disinfection completed", "did I finish"), or hedged ("I think", "probably", "should be",
  "looks like", a trailing "I hope"), unless it is negated: a hedged denial still contradicts,
  because a false denial only delays, while a false confirmation opens a gate.

Corrections: a clause consisting of a retraction ("no", "actually no", "oh no wait") contradicts
the nodes the previous clause affirmed; after a correction marker, a clause that names no node
("yes it is done") takes the previous clause's nodes. An utterance that names no node at all
("not finished yet") is attributed to the *focus* node the caller passes (the node the surgeon
was last talking about) only when it denies; a bare "done" confirms nothing. The last clause about a
node decides its reading. Everything is a pure function of the text and the procedure's
lexicon: same words, same reading.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import cache
from typing import Final

from roboassist_vla.planner.workflow_knowledge import NodeSpec, Procedure

_CONTRACTIONS: Final = (
    (r"\bcan't\b|\bcannot\b", "can not"),
    (r"\bwon't\b", "will not"),
    (r"\blet's\b", "let us"),
    (r"n't\b", " not"),
    (r"'re\b", " are"),
    (r"'ve\b", " have"),
    (r"'m\b", " am"),
    (r"'ll\b", " will"),
    (r"'d\b", " would"),
    (r"'s\b", " is"),
)
_CLAUSE_BREAK: Final = re.compile(r"[.,;!:…\u2014]+|\s-\s|\b(?:but|and|though|although)\b")
_WORD: Final = re.compile(r"[a-z]+|\?")

_COMPLETION: Final = frozenset(
    {"done", "complete", "completed", "finished", "finish", "over", "through", "ready", "effective"}
)
_COMPLETION_PHRASES: Final = (("all", "set"), ("good", "to", "go"), ("wrapped", "up"), ("taken", "care"))
_NEGATION: Final = frozenset({"not", "never", "no", "without", "incomplete", "unfinished", "nope"})
_PROGRESS: Final = frozenset(
    {"still", "ongoing", "almost", "nearly", "more", "soon", "shortly", "continuing", "keep"}
)
_PROGRESS_PHRASES: Final = (
    ("in", "progress"),
    ("not", "quite"),
    ("in", "a", "minute"),
    ("in", "a", "moment"),
    ("in", "a", "second"),
    ("will", "be"),
    ("going", "to"),
    ("about", "to"),
    ("yet", "to"),
    ("to", "go"),
)
_HEDGES: Final = frozenset(
    {"think", "guess", "believe", "probably", "maybe", "perhaps", "might", "should", "seems", "seem",
     "hope", "suppose", "likely", "possibly", "wonder", "apparently", "presumably"}
)  # fmt: skip
_HEDGE_PHRASES: Final = (("looks", "like"), ("could", "be"), ("pretty", "sure"), ("i", "hope"))
_QUESTION_START: Final = frozenset(
    {"is", "are", "was", "were", "did", "do", "does", "has", "have", "had", "can", "could", "shall",
     "should", "will", "would", "may", "what", "when", "where", "why", "how", "whether", "isnt"}
)  # fmt: skip
_QUESTION_WORDS: Final = frozenset({"whether", "if"})
_MARKER_WORDS: Final = frozenset(
    {"no", "wait", "actually", "sorry", "oh", "hmm", "hold", "hang", "on", "scratch", "that", "correction",
     "rather", "um", "uh", "nope", "okay", "ok", "well"}
)  # fmt: skip
_RETRACTION_WORDS: Final = frozenset({"no", "nope"})
_CORRECTION_WORDS: Final = frozenset({"wait", "actually", "sorry", "scratch", "correction", "rather"})
#: Words that introduce the next action: "ready to/for X", "let us X", "start X", "can X".
_NEXT_LEADS: Final = (("ready", "to"), ("ready", "for"), ("let", "us"), ("start",), ("begin",), ("can",))
_NEXT_SKIP: Final = frozenset({"start", "starting", "begin", "the", "with", "a", "to"})


@dataclass(frozen=True, slots=True)
class NodeLexicon:
    """The stems the reader matches for one node of a procedure."""

    node_id: str
    topics: tuple[str, ...]
    states: tuple[tuple[str, ...], ...]
    inverse: tuple[str, ...]
    next_action: tuple[str, ...]


@cache
def lexicon(procedure: Procedure) -> tuple[NodeLexicon, ...]:
    """Per node: its topics, states and next-action stems (default: the next stage's topics)."""
    nodes = procedure.nodes
    out = []
    for k, node in enumerate(nodes):
        following = nodes[k + 1].voice_topics if k + 1 < len(nodes) else ()
        out.append(
            NodeLexicon(
                node.node_id,
                node.voice_topics or _topics_from_phrases(node),
                tuple(tuple(s.split()) for s in node.voice_states),
                node.voice_inverse,
                node.voice_next or following,
            )
        )
    return tuple(out)


def _topics_from_phrases(node: NodeSpec) -> tuple[str, ...]:
    """Without ``voice_topics``: the first content word of each listed phrase, as a stem."""
    stems = []
    for phrase in node.voice_confirm:
        words = [w for w in _WORD.findall(phrase) if w not in _COMPLETION and len(w) > 3]
        if words:
            stems.append(words[0][:6])
    return tuple(dict.fromkeys(stems))


def normalize(text: str) -> str:
    """Lower case, curly apostrophes straightened, contractions expanded ("isn't" → "is not")."""
    text = text.lower().replace("\u2019", "'")
    for pattern, repl in _CONTRACTIONS:
        text = re.sub(pattern, repl, text)
    return text


def clauses(text: str) -> list[list[str]]:
    """Word lists of the clauses of a normalized utterance; a ``?`` stays as the clause's last word."""
    parts: list[list[str]] = []
    for chunk in _CLAUSE_BREAK.split(text):
        for piece in re.split(r"(?<=\?)", chunk):
            words = _WORD.findall(piece)
            if words:
                parts.append(words)
    return parts


def _has_phrase(words: list[str], phrases: tuple[tuple[str, ...], ...]) -> bool:
    return any(_find(words, p) >= 0 for p in phrases)


def _find(words: list[str], phrase: tuple[str, ...]) -> int:
    n = len(phrase)
    for i in range(len(words) - n + 1):
        if tuple(words[i : i + n]) == phrase:
            return i
    return -1


def _stem_at(words: list[str], stems: tuple[str, ...]) -> int:
    return next((i for i, w in enumerate(words) if any(w.startswith(s) for s in stems)), -1)


@dataclass(frozen=True, slots=True)
class _Clause:
    """What one clause says: per node it is about, affirms (True) / contradicts (False) / None."""

    readings: dict[str, bool | None]
    marker: bool
    retraction: bool
    correction: bool
    topicless: bool | None
    hedge_only: bool


def _next_action(words: list[str], lex: tuple[NodeLexicon, ...]) -> tuple[int, str | None]:
    """Start of a next-action phrase and the node it completes (-1, None if there is none)."""
    for lead in _NEXT_LEADS:
        i = _find(words, lead)
        if i < 0:
            continue
        j = i + len(lead)
        while j < len(words) and words[j] in _NEXT_SKIP:
            j += 1
        if j >= len(words):
            continue
        for node in lex:
            if any(words[j].startswith(s) for s in node.next_action):
                return i, node.node_id
    return -1, None


#: Phrases that state completion through a negative word: "no more irrigation needed".
_NEGATIVE_COMPLETIONS: Final = (("no", "more"), ("nothing", "left"), ("nothing", "more"))
#: Negative words about something else than the node: "no problems".
_NEGATIVE_ASIDES: Final = (("no", "problem"), ("no", "problems"), ("not", "a", "problem"))


def _strip(words: list[str], phrases: tuple[tuple[str, ...], ...]) -> tuple[list[str], bool]:
    """``words`` without every occurrence of ``phrases``, and whether one occurred."""
    found = False
    for phrase in phrases:
        while (i := _find(words, phrase)) >= 0:
            words = words[:i] + words[i + len(phrase) :]
            found = True
    return words, found


def _polarity(words: list[str]) -> tuple[bool, bool, bool, bool]:
    """(negated, in progress, hedged, question) for a clause's words (completion phrases removed)."""
    negated = any(w in _NEGATION for w in words)
    progress = any(w in _PROGRESS for w in words) or _has_phrase(words, _PROGRESS_PHRASES)
    hedged = any(w in _HEDGES for w in words) or _has_phrase(words, _HEDGE_PHRASES)
    question = bool(words) and (
        words[-1] == "?" or words[0] in _QUESTION_START or any(w in _QUESTION_WORDS for w in words)
    )
    return negated, progress, hedged, question


def _completion(words: list[str], node: NodeLexicon) -> bool:
    """The clause states the node's completion (before negation is considered)."""
    if any(w in _COMPLETION for w in words):
        return True
    if any(_find(words, s) >= 0 for s in node.states):
        return True
    return any(w.endswith("ed") and any(w.startswith(s) for s in node.topics) for w in words)


def _read_clause(words: list[str], lex: tuple[NodeLexicon, ...]) -> _Clause:
    content = [w for w in words if w != "?"]
    marker = bool(content) and all(w in _MARKER_WORDS for w in content)
    retraction = marker and any(w in _RETRACTION_WORDS for w in content)
    correction = marker and any(w in _CORRECTION_WORDS for w in content)
    words, _ = _strip(words, _NEGATIVE_ASIDES)
    words, completes = _strip(words, _NEGATIVE_COMPLETIONS)
    words, stated = _strip(words, _COMPLETION_PHRASES)
    completes |= stated
    if not words:
        return _Clause({}, False, False, False, True if completes else None, False)
    negated, progress, hedged, question = _polarity(words)
    start, completed = _next_action(words, lex)
    scope = words[:start] if start >= 0 else words
    readings: dict[str, bool | None] = {}
    if completed is not None:
        readings[completed] = None if question or hedged else not (negated or progress)
    for node in lex:
        inverse = _stem_at(scope, node.inverse) >= 0
        if node.node_id in readings or not (inverse or _stem_at(scope, node.topics) >= 0):
            continue
        if question:
            readings[node.node_id] = None
        elif inverse:
            # "still feels it" denies, "can't feel anything" affirms: only an explicit negation flips.
            readings[node.node_id] = None if hedged and not negated else negated
        elif negated or progress:
            readings[node.node_id] = False
        elif completes or _completion(scope, node):
            readings[node.node_id] = None if hedged else True
        else:
            readings[node.node_id] = None
    topicless: bool | None = None
    if not readings and not marker and not question:
        if negated or progress:
            topicless = False
        elif not hedged and (
            completes or any(w in _COMPLETION for w in words) or words[0] in ("yes", "yeah")
        ):
            topicless = True
    hedge_only = not readings and not marker and hedged and not negated
    return _Clause(readings, marker, retraction, correction, topicless, hedge_only)


def read_utterance(text: str, procedure: Procedure, focus: str | None = None) -> dict[str, bool]:
    """Node id → True (affirmed) / False (contradicted) for what ``text`` states; absent ⇒ no reading.

    ``focus`` is the node an utterance that names none ("not finished yet") is about; without
    one such an utterance yields nothing.
    """
    lex = lexicon(procedure)
    out: dict[str, bool | None] = {}
    last: dict[str, bool | None] = {}
    corrected = False
    named = False
    for words in clauses(normalize(text)):
        clause = _read_clause(words, lex)
        if clause.retraction:
            for node_id, value in last.items():
                if value:
                    out[node_id] = False
            corrected = True
            continue
        if clause.marker:
            corrected |= clause.correction
            continue
        if clause.hedge_only:
            for node_id in last:
                out[node_id] = None
            continue
        if clause.readings:
            named = True
            out.update(clause.readings)
            last = clause.readings
        elif clause.topicless is not None:
            targets = list(last) if last else ([focus] if focus and not named else [])
            if clause.topicless and not (corrected and last):
                targets = []
            for node_id in targets:
                out[node_id] = clause.topicless
        corrected = False
    return {k: v for k, v in out.items() if v is not None}
