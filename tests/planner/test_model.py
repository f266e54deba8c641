"""Data model: world state, skills, task life cycle, gates, human track, workflow file, tokens."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from roboassist_vla.planner.backends.tokens import TokenCounter
from roboassist_vla.planner.evidence import VisualEvent, VoiceUtterance, apply_evidence
from roboassist_vla.planner.exceptions import (
    InvalidParameter,
    InvalidTransition,
    InvalidWorldState,
    UnknownSkill,
    WorkflowFileError,
)
from roboassist_vla.planner.gating import GatingMap, make_gate
from roboassist_vla.planner.human_track import HumanTrack, NodeSource
from roboassist_vla.planner.robot_task import TaskStatus
from roboassist_vla.planner.skills import default_skill_library
from roboassist_vla.planner.vocabulary import OBJECTS
from roboassist_vla.planner.workflow_knowledge import (
    DEFAULT_WORKFLOW_FILE,
    Procedure,
    default_workflow,
    parse_workflow,
)
from roboassist_vla.planner.world_state import WorldState

K = default_skill_library()


def test_skill_library_has_one_grasp_per_object_and_shared_place_handover() -> None:
    assert {f"grasp_{o}" for o in OBJECTS} | {"navigate", "retreat", "wait", "place", "handover"} == set(
        K.names
    )


def test_parameters_are_checked_by_name() -> None:
    with pytest.raises(UnknownSkill, match="'fly'"):
        K.spec("fly")
    with pytest.raises(InvalidParameter, match="'hand'='third'"):
        K.instantiate("t0", "grasp_gauze", {"hand": "third", "site": "sterile_table"})
    with pytest.raises(InvalidParameter, match=r"'site'.*missing"):
        K.instantiate("t0", "grasp_gauze", {"hand": "right"})
    with pytest.raises(InvalidParameter, match=r"'speed'.*unexpected"):
        K.instantiate("t0", "navigate", {"target": "standby", "speed": 2})
    with pytest.raises(InvalidParameter, match="'seconds'"):
        K.instantiate("t0", "wait", {"seconds": 99})


def test_preconditions_are_physical_and_effects_progress(excision: Procedure) -> None:
    world = WorldState.from_layout("sterile_table", excision.initial_object_sites())
    grasp = K.instantiate("t0", "grasp_gauze", {"hand": "left", "site": "sterile_table"})
    assert world.unmet(grasp.precondition) == ()
    after = world.apply(grasp.effect)
    assert after.held_by("left") == "gauze" and after.site_of("gauze") is None
    place = K.instantiate("t1", "place", {"object": "gauze", "hand": "left", "site": "handover_table/slot_0"})
    assert [str(lit) for lit in after.unmet(place.precondition)] == ["robot_at(handover_table)"]
    at_table = after.apply(K.instantiate("t2", "navigate", {"target": "handover_table"}).effect)
    placed = at_table.apply(place.effect)
    assert placed.free_slots() == ("handover_table/slot_1", "handover_table/slot_2")
    assert placed.unmet(place.precondition)  # slot now occupied (resource), gauze no longer held


def test_world_state_rejects_inconsistent_layouts() -> None:
    with pytest.raises(InvalidWorldState, match=r"object_sites\.syringe.*already holds gauze"):
        WorldState.from_layout(
            "standby", {"gauze": "handover_table/slot_0", "syringe": "handover_table/slot_0"}
        )
    with pytest.raises(InvalidWorldState, match="robot_location"):
        WorldState.from_layout("kitchen", {})


def test_task_life_cycle() -> None:
    task = K.instantiate("t0", "retreat", {})
    running = task.with_status(TaskStatus.EXECUTING)
    assert running.with_status(TaskStatus.COMPLETED).status is TaskStatus.COMPLETED
    with pytest.raises(InvalidTransition, match="'t0'"):
        running.with_status(TaskStatus.COMPLETED).with_status(TaskStatus.PENDING)
    with pytest.raises(InvalidTransition):
        task.with_status(TaskStatus.COMPLETED)  # must execute first


def test_empty_gate_is_open_and_and_over_nodes(excision: Procedure) -> None:
    track = HumanTrack()
    for node in ("field_prepared", "disinfection_completed"):
        track = track.predict(excision.node_template(node))
    phi = GatingMap((("t1", make_gate(("field_prepared", "disinfection_completed"), track)),))
    assert phi.g("t0", track)  # φ(t0) = ∅ ⇒ g = 1
    assert not phi.g("t1", track)
    track, _ = apply_evidence(track, (VoiceUtterance("the field is ready", 1.0),), excision)
    assert not phi.g("t1", track)  # AND: one of two confirmed
    track, _ = apply_evidence(track, (VisualEvent("disinfection_completed", True, 2.0),), excision)
    assert phi.g("t1", track)


def test_voice_contradiction_is_matched_before_confirmation(excision: Procedure) -> None:
    track, delta = apply_evidence(HumanTrack(), (VoiceUtterance("Disinfection is done.", 1.0),), excision)
    node = track.node("disinfection_completed")
    assert delta.confirmed == {"disinfection_completed"} and node.source is NodeSource.VOICE
    track, delta = apply_evidence(track, (VoiceUtterance("wait, disinfection is not done", 2.0),), excision)
    assert delta.revoked == {"disinfection_completed"} and not track.tau("disinfection_completed")


def test_non_admissible_channel_does_not_confirm() -> None:
    wound = default_workflow().procedure("wound_dressing")
    # wound_assessed admits voice only: a visual detection is recorded but τ stays 0.
    track, delta = apply_evidence(HumanTrack(), (VisualEvent("wound_assessed", True, 1.0),), wound)
    assert not track.tau("wound_assessed") and not delta.confirmed
    assert len(track.node("wound_assessed").evidence) == 1


def test_shipped_workflow_has_three_procedures_and_the_paper_example() -> None:
    wf = default_workflow()
    assert len(wf.procedures) >= 3
    used = {n.obj for p in wf.procedures for n in p.needs}
    assert used == set(OBJECTS)
    excision = wf.procedure("minor_excision")
    gated = {n.obj for n in excision.needs_gated_by("disinfection_completed")}
    assert gated == {"surgical_instrument", "gauze"}


@pytest.mark.parametrize(
    ("path", "value", "field"),
    [
        (
            ("procedures", 0, "stages", 1, "needs", 0, "object"),
            "scalpel",
            "procedures[0].stages[1].needs[0].object",
        ),
        (
            ("procedures", 0, "stages", 0, "needs", 1, "gated_by"),
            ["nope"],
            "procedures[0].stages[0].needs[1].gated_by",
        ),
        (
            ("procedures", 0, "stages", 0, "completion", "channels"),
            ["smell"],
            "procedures[0].stages[0].completion.channels",
        ),
        (("procedures", 0, "stages", 0, "duration_s"), [5, 1], "procedures[0].stages[0].duration_s"),
        (
            ("procedures", 1, "stages", 0, "needs", 0, "mode"),
            "throw",
            "procedures[1].stages[0].needs[0].mode",
        ),
    ],
)
def test_workflow_errors_name_the_field(path: tuple, value: object, field: str) -> None:
    data = yaml.safe_load(Path(DEFAULT_WORKFLOW_FILE).read_text())
    target = data
    for key in path[:-1]:
        target = target[key]
    target[path[-1]] = value
    with pytest.raises(WorkflowFileError) as err:
        parse_workflow(data, "procedures.yaml")
    assert err.value.field == field and field in str(err.value)


def test_tokenizer_is_the_real_o200k_vocabulary() -> None:
    counter = TokenCounter()
    assert counter.count("hello world") == 2  # o200k_base: [24912, 2375], as tiktoken
    assert TokenCounter("cl100k_base").count("hello world") == 2
    messages = [{"role": "user", "content": "hello world"}]
    assert counter.count_messages(messages) == 3 + 3 + counter.count("user") + 2
