"""Examples from the paper's text (section "Interactive planning and online process alignment")."""

from __future__ import annotations

from roboassist_vla.planner.agent_step import RoboAssistAgent
from roboassist_vla.planner.evidence import ExplicitConfirmation, VisualEvent, VoiceUtterance
from roboassist_vla.planner.human_track import NodeSource
from roboassist_vla.planner.memory import OrderUpdate
from roboassist_vla.planner.observations import Dispatch, Interrupt, Observations, TaskFeedback
from roboassist_vla.planner.robot_task import TaskRole, TaskStatus
from roboassist_vla.planner.skills import default_skill_library
from roboassist_vla.planner.workflow_knowledge import Procedure

from .conftest import run_until_blocked, start_world


def _deliver_task(state, obj: str):
    return next(t for t in state.tasks if t.role is TaskRole.DELIVER and t.param("object") == obj)


def _confirm_field(agent: RoboAssistAgent, state, time: float):
    """Confirm field_prepared and let the agent deliver everything up to the disinfection gate."""
    result = agent.step(state, Observations(time, evidence=(VoiceUtterance("the field is ready", time),)))
    state, time, _ = run_until_blocked(agent, result.state, time)
    return state, time


def test_disinfection_gates_both_instrument_and_gauze(excision: Procedure) -> None:
    agent = RoboAssistAgent(excision)
    state, time, _ = run_until_blocked(agent, agent.initial_state(start_world(excision)))
    state, time = _confirm_field(agent, state, time)
    instrument, gauze = _deliver_task(state, "surgical_instrument"), _deliver_task(state, "gauze")
    # One human-process node gates two robot tasks: φ(instrument) = φ(gauze) = {disinfection_completed}.
    assert state.phi.phi(instrument.task_id) == state.phi.phi(gauze.task_id) == {"disinfection_completed"}
    # Preparatory tasks ran (ungated, φ = ∅): the robot holds the instrument at the operating table.
    assert state.world.robot_location == "operating_table"
    assert state.world.hand_of("surgical_instrument") is not None
    assert state.tasks[state.index_of(instrument.task_id)].status is TaskStatus.PENDING
    # The gate opens for both with one confirmation.
    time += 1
    result = agent.step(
        state, Observations(time, evidence=(VisualEvent("disinfection_completed", True, time),))
    )
    assert [c.task.task_id for c in result.commands if isinstance(c, Dispatch)] == [instrument.task_id]
    assert result.state.phi.g(gauze.task_id, result.state.track)
    state, _, results = run_until_blocked(agent, result.state, time)
    dispatched = [c.task.task_id for r in results for c in r.commands if isinstance(c, Dispatch)]
    assert gauze.task_id in dispatched


def test_prediction_never_opens_a_gate(excision: Procedure) -> None:
    agent = RoboAssistAgent(excision)
    state, time, _ = run_until_blocked(agent, agent.initial_state(start_world(excision)))
    node = state.track.node("field_prepared")
    assert node.source is NodeSource.INFERENCE and not node.confirmed
    bottle = _deliver_task(state, "bottle")
    # Far past the stage's expected duration: the agent predicts completion, but the gate stays shut.
    late = time + 10 * excision.stages[0].duration_s[1]
    result = agent.step(state, Observations(late))
    assert result.commands == ()
    assert not result.state.phi.g(bottle.task_id, result.state.track)
    # Unintelligible voice and a non-admissible channel leave it unconfirmed too (missing evidence).
    result = agent.step(
        result.state, Observations(late + 1, evidence=(VoiceUtterance("hmm, okay", late + 1),))
    )
    assert result.commands == () and not result.state.track.tau("field_prepared")
    # Explicit confirmation satisfies τ.
    result = agent.step(
        result.state,
        Observations(late + 2, evidence=(ExplicitConfirmation("field_prepared", True, late + 2),)),
    )
    assert [c.task.task_id for c in result.commands if isinstance(c, Dispatch)] == [bottle.task_id]


def test_contradictory_evidence_revokes_confirmation_and_dependents(excision: Procedure) -> None:
    agent = RoboAssistAgent(excision)
    state, time, _ = run_until_blocked(agent, agent.initial_state(start_world(excision)))
    state, time = _confirm_field(agent, state, time)
    time += 1
    result = agent.step(
        state, Observations(time, evidence=(VisualEvent("disinfection_completed", True, time),))
    )
    (handover,) = [c.task for c in result.commands if isinstance(c, Dispatch)]
    assert handover.skill == "handover" and handover.param("object") == "surgical_instrument"
    gauze_before = _deliver_task(result.state, "gauze")
    # While the handover executes, the surgeon says disinfection is not done.
    time += 1
    result = agent.step(
        result.state, Observations(time, evidence=(VoiceUtterance("No, still disinfecting", time),))
    )
    node = result.state.track.node("disinfection_completed")
    assert not node.confirmed and node.revocations == 1
    assert result.commands == (Interrupt(handover.task_id, result.commands[0].reason),)
    # The executor reports the resulting state (still holding the instrument); the agent regenerates
    # the dependent deliveries, gated again and waiting for fresh evidence.
    time += 1
    world = result.state.world
    result = agent.step(
        result.state,
        Observations(time, feedback=(TaskFeedback(handover.task_id, TaskStatus.CANCELED, world),)),
    )
    state = result.state
    assert result.commands == ()
    assert state.tasks[state.index_of(handover.task_id)].status is TaskStatus.CANCELED
    new_gauze = _deliver_task(state, "gauze")
    assert new_gauze.task_id != gauze_before.task_id and state.index_of(gauze_before.task_id) is None
    new_instrument = next(
        t
        for t in state.tasks
        if t.status is TaskStatus.PENDING
        and t.skill == "handover"
        and t.param("object") == "surgical_instrument"
    )
    assert new_instrument.task_id != handover.task_id
    for task in (new_instrument, new_gauze):
        assert task.status is TaskStatus.PENDING and not state.phi.g(task.task_id, state.track)
        assert not state.phi.gate(task.task_id).invalidated_by(state.track)  # fresh gates
    assert state.planning_calls[-1].k_star == state.index_of(handover.task_id) + 1


def _gauze_grasp_executing(agent: RoboAssistAgent, excision: Procedure):
    """The instrument delivered, the gauze's grasp executing: (state, time, world)."""
    state, time, _ = run_until_blocked(agent, agent.initial_state(start_world(excision)))
    state, time = _confirm_field(agent, state, time)
    time += 1
    state = agent.step(
        state, Observations(time, evidence=(VisualEvent("disinfection_completed", True, time),))
    ).state
    # Deliver the instrument, then start the gauze errand until its grasp is executing.
    world = state.world
    result = None
    for _ in range(10):
        running = state.executing
        if running is not None and running.skill == "grasp_gauze":
            break
        time += 1
        world = world.apply(running.effect)
        result = agent.step(
            state, Observations(time, feedback=(TaskFeedback(running.task_id, TaskStatus.COMPLETED, world),))
        )
        state = result.state
    return state, time, world


def test_order_change_while_grasp_executes(excision: Procedure) -> None:
    agent = RoboAssistAgent(excision)
    state, time, world = _gauze_grasp_executing(agent, excision)
    grasp = state.executing
    assert grasp is not None and grasp.skill == "grasp_gauze"
    completed_before = [t.task_id for t in state.tasks if t.status is TaskStatus.COMPLETED]
    # The excision stage's aluminum box is anticipated; the surgeon now wants it before the gauze.
    time += 1
    result = agent.step(state, Observations(time, updates=(OrderUpdate(("aluminum_box", "gauze"), time),)))
    # The grasp is still useful (the gauze is still needed, only later): it is not interrupted, and
    # the new plan carries the gauze instead of walking back for it.
    assert not any(isinstance(c, Interrupt) for c in result.commands)
    state = result.state
    assert state.executing is not None and state.executing.task_id == grasp.task_id
    # Completed records are kept in place, never repeated; the new queue serves the new order.
    assert [t.task_id for t in state.tasks if t.status is TaskStatus.COMPLETED] == completed_before
    pending = [t for t in state.tasks if t.status is TaskStatus.PENDING]
    deliveries = [t.param("object") for t in pending if t.role is TaskRole.DELIVER]
    assert deliveries[:2] == ["aluminum_box", "gauze"]
    assert not any(t.skill == "grasp_gauze" for t in pending)
    call = state.planning_calls[-1]
    # k* lands on the executing grasp (its requirement moved); the grasp is kept, regeneration
    # starts after it, and the still-valid tasks after the window are kept too.
    assert call.k_star == state.index_of(grasp.task_id) and call.trigger == "request_update"
    assert call.kept > 0
    # The executor finishes the grasp; the box is delivered with the other hand, then the gauze.
    time += 1
    world = world.apply(grasp.effect)
    fb = TaskFeedback(grasp.task_id, TaskStatus.COMPLETED, world)
    state, _, _ = run_until_blocked(
        agent, agent.step(state, Observations(time, feedback=(fb,))).state, time, 40
    )
    assert state.memory.delivered >= {"excision.aluminum_box"}


def test_order_change_interrupts_a_grasp_that_would_take_the_only_hand(excision: Procedure) -> None:
    """A one-hand robot keeps no grasp of an object whose delivery moved behind one it has not grasped:
    carrying it would mean putting it back before the new first grasp (a place, the walk and the
    grasp again), so the grasp is interrupted and the new first object is grasped instead."""
    agent = RoboAssistAgent(excision, skills=default_skill_library(hands=("right",)))
    state, time, world = _gauze_grasp_executing(agent, excision)
    grasp = state.executing
    assert grasp is not None and grasp.skill == "grasp_gauze" and grasp.param("hand") == "right"
    time += 1
    result = agent.step(state, Observations(time, updates=(OrderUpdate(("aluminum_box", "gauze"), time),)))
    assert result.commands == (Interrupt(grasp.task_id, result.commands[0].reason),)
    # The executor reports the interrupted grasp (nothing held); the new plan grasps the box first and
    # never stows the gauze.
    time += 1
    fb = TaskFeedback(grasp.task_id, TaskStatus.CANCELED, world)
    result = agent.step(result.state, Observations(time, feedback=(fb,)))
    state = result.state
    pending = [t for t in state.tasks if t.status.unfinished]
    grasps = [t.skill for t in pending if t.skill.startswith("grasp_")]
    assert grasps[:2] == ["grasp_aluminum_box", "grasp_gauze"]
    assert not any(t.role is TaskRole.STOW for t in pending)
