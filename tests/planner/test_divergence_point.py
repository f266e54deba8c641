"""k*: the earliest unfinished task whose requirement, dependency or precondition is invalidated."""

from __future__ import annotations

from dataclasses import replace

from roboassist_vla.planner.divergence_point import DivergenceReason, find_divergence
from roboassist_vla.planner.gating import GatingMap, make_gate
from roboassist_vla.planner.human_track import Channel, EvidenceRecord, HumanTrack
from roboassist_vla.planner.memory import OrderUpdate, Requirement, TaskMemory
from roboassist_vla.planner.robot_task import TaskRole, TaskStatus
from roboassist_vla.planner.skills import default_skill_library
from roboassist_vla.planner.workflow_knowledge import DeliveryMode, Procedure
from roboassist_vla.planner.world_state import WorldState

from .conftest import start_world

K = default_skill_library()


def _queue(reqs: list[Requirement]):
    """Handcrafted plan: for each requirement navigate, grasp, navigate, handover."""
    tasks, n = [], 0
    for r in reqs:
        for skill, params, role in (
            ("navigate", {"target": "sterile_table"}, TaskRole.PREPARE),
            (f"grasp_{r.obj}", {"hand": "right", "site": "sterile_table"}, TaskRole.PREPARE),
            ("navigate", {"target": "operating_table"}, TaskRole.PREPARE),
            ("handover", {"object": r.obj, "hand": "right"}, TaskRole.DELIVER),
        ):
            tasks.append(K.instantiate(f"t{n}", skill, params, r.req_id, role, r.key))
            n += 1
    return tuple(tasks)


def _reqs() -> list[Requirement]:
    return [
        Requirement(f"r.{o}", o, DeliveryMode.HANDOVER, ("disinfection_completed",), 1)
        for o in ("surgical_instrument", "gauze", "syringe")
    ]


def _track(excision: Procedure) -> HumanTrack:
    return HumanTrack().predict(excision.node_template("disinfection_completed"))


def test_future_precondition_established_by_prefix_is_not_a_divergence(excision: Procedure) -> None:
    reqs = _reqs()
    tasks = _queue(reqs)
    # Robot at standby holding nothing: grasp's robot_at(sterile_table) is unmet *now*, but t0 establishes it.
    world = start_world(excision)
    assert world.unmet(tasks[1].precondition)
    assert find_divergence(tasks, GatingMap(), _track(excision), TaskMemory(tuple(reqs)), world) is None


def test_precondition_no_longer_establishable(excision: Procedure) -> None:
    reqs = _reqs()
    tasks = _queue(reqs)
    sites = excision.initial_object_sites()
    sites["gauze"] = "handover_table/slot_2"  # staff moved the gauze: grasp at t5 can no longer succeed
    world = WorldState.from_layout("standby", sites)
    div = find_divergence(tasks, GatingMap(), _track(excision), TaskMemory(tuple(reqs)), world)
    # The grasp (t5) fails; its sub-plan starts at t4 (walk to the sterile table for the gauze), which
    # only served that broken chain, so k* = 4. The instrument's tasks t0-t3 are retained.
    assert div is not None and div.index == 4 and div.reason is DivergenceReason.PRECONDITION
    assert "#5: object_at(gauze, sterile_table)" in div.detail


def test_order_update_diverges_at_first_moved_requirement(excision: Procedure) -> None:
    reqs = _reqs()
    tasks = _queue(reqs)
    memory = TaskMemory(tuple(reqs)).apply(OrderUpdate(("syringe", "gauze"), 1.0))
    div = find_divergence(tasks, GatingMap(), _track(excision), memory, start_world(excision))
    # The instrument's tasks (0-3) stay valid; the gauze's first task (4) is the earliest affected.
    assert div is not None and (div.index, div.reason) == (4, DivergenceReason.ORDER)


def test_completed_prefix_is_skipped_and_cancel_invalidates(excision: Procedure) -> None:
    reqs = _reqs()
    tasks = list(_queue(reqs))
    for j in range(4):
        tasks[j] = replace(tasks[j], status=TaskStatus.COMPLETED)
    memory = TaskMemory(tuple(reqs), delivered=frozenset({"r.surgical_instrument"}))
    world = start_world(excision, robot="operating_table")
    assert find_divergence(tuple(tasks), GatingMap(), _track(excision), memory, world) is None
    canceled = replace(memory, canceled=frozenset({"r.syringe"}))
    div = find_divergence(tuple(tasks), GatingMap(), _track(excision), canceled, world)
    assert div is not None and (div.index, div.reason) == (8, DivergenceReason.REQUIREMENT)


def test_revoked_gate_invalidates_dependents_only(excision: Procedure) -> None:
    reqs = _reqs()
    tasks = _queue(reqs)
    track = _track(excision)
    phi = GatingMap(
        tuple(
            (t.task_id, make_gate(("disinfection_completed",), track))
            for t in tasks
            if t.role is TaskRole.DELIVER
        )
    )
    yes = EvidenceRecord("disinfection_completed", Channel.VISUAL, True, 1.0)
    no = EvidenceRecord("disinfection_completed", Channel.VOICE, False, 2.0)
    template = excision.node_template("disinfection_completed")
    track, _ = track.record(template, yes)
    assert find_divergence(tasks, phi, track, TaskMemory(tuple(reqs)), start_world(excision)) is None
    track, delta = track.record(template, no)
    assert delta.revoked == {"disinfection_completed"}
    div = find_divergence(tasks, phi, track, TaskMemory(tuple(reqs)), start_world(excision))
    # Preparatory tasks t0-t2 are ungated and stay; the first dependent (the handover t3) diverges.
    assert div is not None and (div.index, div.reason) == (3, DivergenceReason.DEPENDENCY)


def test_uncovered_requirement_appends(excision: Procedure) -> None:
    reqs = _reqs()
    tasks = _queue(reqs[:2])
    div = find_divergence(
        tasks, GatingMap(), _track(excision), TaskMemory(tuple(reqs)), start_world(excision)
    )
    assert div is not None and (div.index, div.reason) == (8, DivergenceReason.UNCOVERED)
    assert div.requirement_id == "r.syringe"
