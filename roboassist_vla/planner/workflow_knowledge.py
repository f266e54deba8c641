"""Workflow knowledge: surgical procedures as stages with human-process nodes and assistance needs.

The data lives in ``workflows/procedures.yaml`` (format documented at its top); this module parses
and validates it into frozen dataclasses. Validation errors are :class:`WorkflowFileError` with
the dotted path of the offending field.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from functools import cache, cached_property
from pathlib import Path
from typing import Any

import yaml

from roboassist_vla.planner.exceptions import WorkflowFileError
from roboassist_vla.planner.human_track import (
    Channel,
    EvidenceCriterion,
    HumanNode,
    NodeSource,
    ProcessDescription,
)
from roboassist_vla.planner.vocabulary import OBJECTS, SITES, STERILE_TABLE

DEFAULT_WORKFLOW_FILE = Path(__file__).with_name("workflows") / "procedures.yaml"


class DeliveryMode(StrEnum):
    HANDOVER = "handover"
    PLACE = "place"


@dataclass(frozen=True, slots=True)
class NodeSpec:
    node_id: str
    stage: str
    description: str
    entities: tuple[str, ...]
    channels: frozenset[Channel]
    voice_confirm: tuple[str, ...]
    voice_contradict: tuple[str, ...]
    visual_event: str
    #: Word stems that name the node's activity or state (``disinfect`` matches "disinfection",
    #: "disinfecting", "disinfected"); the utterance reader needs one to attribute a reading here.
    voice_topics: tuple[str, ...] = ()
    #: Node-specific completion predicates ("numb", "in place"), read only beside a topic.
    voice_states: tuple[str, ...] = ()
    #: Stems whose negation affirms the node ("can't feel anything" ⇒ the anesthetic works).
    voice_inverse: tuple[str, ...] = ()
    #: The noun the paraphrase generator speaks about ("disinfection"); empty ⇒ the first topic.
    voice_subject: str = ""
    #: Stems of the next action ("ready to close" ⇒ this node); empty ⇒ the next stage's topics.
    voice_next: tuple[str, ...] = ()

    def template(self, needs: tuple[str, ...] = ()) -> HumanNode:
        """A fresh node u_i for U (source set by whoever inserts it: prediction or evidence)."""
        return HumanNode(
            node_id=self.node_id,
            eta=ProcessDescription(self.description, self.stage, self.entities, needs),
            source=NodeSource.INFERENCE,
            criterion=EvidenceCriterion(self.node_id, self.channels),
        )


@dataclass(frozen=True, slots=True)
class NeedSpec:
    need_id: str
    stage: str
    stage_index: int
    obj: str
    mode: DeliveryMode
    gated_by: tuple[str, ...]
    source: str = STERILE_TABLE


@dataclass(frozen=True, slots=True)
class StageSpec:
    stage_id: str
    description: str
    duration_s: tuple[float, float]
    completion: NodeSpec
    needs: tuple[NeedSpec, ...]

    @property
    def expected_duration_s(self) -> float:
        return 0.5 * (self.duration_s[0] + self.duration_s[1])


@dataclass(frozen=True)
class Procedure:
    procedure_id: str
    title: str
    stages: tuple[StageSpec, ...]

    @cached_property
    def needs(self) -> tuple[NeedSpec, ...]:
        """All needs in the required delivery order."""
        return tuple(n for s in self.stages for n in s.needs)

    @cached_property
    def nodes(self) -> tuple[NodeSpec, ...]:
        return tuple(s.completion for s in self.stages)

    def node(self, node_id: str) -> NodeSpec:
        for spec in self.nodes:
            if spec.node_id == node_id:
                return spec
        raise KeyError(node_id)

    def needs_gated_by(self, node_id: str) -> tuple[NeedSpec, ...]:
        return tuple(n for n in self.needs if node_id in n.gated_by)

    def node_template(self, node_id: str) -> HumanNode:
        """u_i for ``node_id`` with η listing the objects whose delivery it gates."""
        return self.node(node_id).template(tuple(n.obj for n in self.needs_gated_by(node_id)))

    def initial_object_sites(self) -> dict[str, str]:
        """Where each object of the procedure rests before the episode (plus unused objects)."""
        sites = {o: STERILE_TABLE for o in OBJECTS}
        sites.update({n.obj: n.source for n in self.needs})
        return sites


@dataclass(frozen=True, slots=True)
class WorkflowKnowledge:
    procedures: tuple[Procedure, ...]

    def procedure(self, procedure_id: str) -> Procedure:
        for p in self.procedures:
            if p.procedure_id == procedure_id:
                return p
        raise WorkflowFileError("workflow", "procedures", f"no procedure {procedure_id!r}")

    @property
    def ids(self) -> tuple[str, ...]:
        return tuple(p.procedure_id for p in self.procedures)


def _get(data: Any, key: str, path: str, src: str, kind: type | tuple[type, ...]) -> Any:
    if not isinstance(data, dict) or key not in data:
        raise WorkflowFileError(src, f"{path}.{key}" if path else key, "missing")
    value = data[key]
    if not isinstance(value, kind):
        raise WorkflowFileError(
            src, f"{path}.{key}" if path else key, f"expected {kind}, got {type(value).__name__}"
        )
    return value


def _strings(data: Any, key: str, path: str, src: str) -> tuple[str, ...]:
    values = _get(data, key, path, src, list)
    for i, v in enumerate(values):
        if not isinstance(v, str):
            raise WorkflowFileError(src, f"{path}.{key}[{i}]", "expected a string")
    return tuple(values)


def _parse_node(data: Any, path: str, src: str, stage_id: str) -> NodeSpec:
    channels = _strings(data, "channels", path, src)
    try:
        chans = frozenset(Channel(c) for c in channels)
    except ValueError:
        raise WorkflowFileError(
            src, f"{path}.channels", f"{list(channels)} must be from {[c.value for c in Channel]}"
        ) from None
    if not chans:
        raise WorkflowFileError(src, f"{path}.channels", "needs at least one channel")
    return NodeSpec(
        node_id=_get(data, "node", path, src, str),
        stage=stage_id,
        description=_get(data, "description", path, src, str),
        entities=_strings(data, "entities", path, src),
        channels=chans,
        voice_confirm=tuple(s.lower() for s in _strings(data, "voice_confirm", path, src)),
        voice_contradict=tuple(s.lower() for s in _strings(data, "voice_contradict", path, src)),
        visual_event=_get(data, "visual_event", path, src, str),
        voice_subject=str(data.get("voice_subject", "")).lower(),
        **{key: _optional_lower(data, key, path, src) for key in _LEXICON_KEYS},
    )


_LEXICON_KEYS = ("voice_topics", "voice_states", "voice_inverse", "voice_next")


def _optional_lower(data: Any, key: str, path: str, src: str) -> tuple[str, ...]:
    """An optional list of lexicon strings, lower-cased; absent ⇒ empty."""
    if key not in data:
        return ()
    return tuple(s.lower() for s in _strings(data, key, path, src))


def _parse_procedure(data: Any, path: str, src: str) -> Procedure:
    pid = _get(data, "id", path, src, str)
    stages: list[StageSpec] = []
    known_nodes: set[str] = set()
    used_objects: set[str] = set()
    for si, sdata in enumerate(_get(data, "stages", path, src, list)):
        spath = f"{path}.stages[{si}]"
        sid = _get(sdata, "id", spath, src, str)
        dur = _get(sdata, "duration_s", spath, src, list)
        if len(dur) != 2 or not all(isinstance(d, int | float) for d in dur) or not 0 < dur[0] <= dur[1]:
            raise WorkflowFileError(
                src, f"{spath}.duration_s", f"{dur!r} must be [min, max] with 0 < min ≤ max"
            )
        node = _parse_node(_get(sdata, "completion", spath, src, dict), f"{spath}.completion", src, sid)
        if node.node_id in known_nodes:
            raise WorkflowFileError(src, f"{spath}.completion.node", f"duplicate node {node.node_id!r}")
        known_nodes.add(node.node_id)
        needs = []
        for ni, ndata in enumerate(_get(sdata, "needs", spath, src, list)):
            npath = f"{spath}.needs[{ni}]"
            obj = _get(ndata, "object", npath, src, str)
            if obj not in OBJECTS:
                raise WorkflowFileError(src, f"{npath}.object", f"{obj!r} is not one of {list(OBJECTS)}")
            if obj in used_objects:
                raise WorkflowFileError(
                    src, f"{npath}.object", f"{obj!r} is needed twice in procedure {pid!r}"
                )
            used_objects.add(obj)
            mode = _get(ndata, "mode", npath, src, str)
            if mode not in DeliveryMode.__members__.values():
                raise WorkflowFileError(src, f"{npath}.mode", f"{mode!r} must be handover or place")
            gates = _strings(ndata, "gated_by", npath, src)
            for g in gates:
                if g not in known_nodes:
                    raise WorkflowFileError(
                        src, f"{npath}.gated_by", f"{g!r} is not a node of this or an earlier stage"
                    )
            source = ndata.get("source", STERILE_TABLE)
            if source not in SITES:
                raise WorkflowFileError(src, f"{npath}.source", f"{source!r} is not one of {list(SITES)}")
            needs.append(NeedSpec(f"{sid}.{obj}", sid, si, obj, DeliveryMode(mode), gates, source))
        stages.append(
            StageSpec(
                sid,
                _get(sdata, "description", spath, src, str),
                (float(dur[0]), float(dur[1])),
                node,
                tuple(needs),
            )
        )
    if not stages:
        raise WorkflowFileError(src, f"{path}.stages", "a procedure needs at least one stage")
    return Procedure(pid, _get(data, "title", path, src, str), tuple(stages))


def parse_workflow(data: Any, source: str = "<workflow>") -> WorkflowKnowledge:
    """Validate a loaded YAML document into :class:`WorkflowKnowledge`."""
    version = _get(data, "format_version", "", source, int)
    if version != 1:
        raise WorkflowFileError(source, "format_version", f"unsupported version {version}")
    procedures = tuple(
        _parse_procedure(p, f"procedures[{i}]", source)
        for i, p in enumerate(_get(data, "procedures", "", source, list))
    )
    ids = [p.procedure_id for p in procedures]
    if len(set(ids)) != len(ids):
        raise WorkflowFileError(source, "procedures", f"duplicate procedure ids in {ids}")
    return WorkflowKnowledge(procedures)


def load_workflow(path: str | Path = DEFAULT_WORKFLOW_FILE) -> WorkflowKnowledge:
    path = Path(path)
    with path.open(encoding="utf-8") as fh:
        return parse_workflow(yaml.safe_load(fh), str(path))


@cache
def default_workflow() -> WorkflowKnowledge:
    """The shipped procedures (parsed once per process)."""
    return load_workflow(DEFAULT_WORKFLOW_FILE)
