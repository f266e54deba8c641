"""Voice evidence: the utterance reader, the paraphrase generator, and revocation through the agent."""

from __future__ import annotations

import random

from hypothesis import given, settings
from hypothesis import strategies as st

from roboassist_vla.eval.planner_utterances import load_items, score, split_of
from roboassist_vla.planner.agent_step import RoboAssistAgent
from roboassist_vla.planner.divergence_point import DivergenceReason, find_divergence
from roboassist_vla.planner.evidence import FOCUS_WINDOW_S, VoiceUtterance, apply_evidence
from roboassist_vla.planner.human_track import Channel, HumanTrack
from roboassist_vla.planner.observations import Observations
from roboassist_vla.planner.robot_task import TaskStatus
from roboassist_vla.planner.utterance_generator import TRUTH, Intent, surgeon_utterance
from roboassist_vla.planner.utterance_reader import read_utterance
from roboassist_vla.planner.workflow_knowledge import default_workflow

from .conftest import run_until_blocked, start_world

PROCEDURES = default_workflow().procedures
NODES = [(p, n) for p in PROCEDURES for n in p.nodes]


def test_listed_phrases_read_as_their_node() -> None:
    for procedure, node in NODES:
        for phrase in node.voice_confirm:
            assert read_utterance(phrase, procedure, node.node_id) == {node.node_id: True}, phrase
        for phrase in node.voice_contradict:
            assert read_utterance(phrase, procedure, node.node_id) == {node.node_id: False}, phrase


def test_paper_negations_and_questions_do_not_confirm() -> None:
    excision = default_workflow().procedure("minor_excision")
    for text in ("disinfection is not done", "not finished yet", "is the disinfection completed?",
                 "is the disinfection completed", "I think the disinfection is done",
                 "disinfection completed, no wait, not yet"):  # fmt: skip
        reading = read_utterance(text, excision, "disinfection_completed")
        assert True not in reading.values(), text
    assert read_utterance("disinfection is not done", excision) == {"disinfection_completed": False}
    # Negation scope ends at the clause: "no problems" does not deny the completion.
    assert read_utterance("disinfection finished, no problems", excision) == {"disinfection_completed": True}


def test_held_out_utterance_set() -> None:
    items = load_items()
    assert {split_of(it.text) for it in items} == {"dev", "heldout"}
    for split in ("dev", "heldout"):
        result = score(items, split)
        assert result.correct.rate >= 0.98, (split, result.errors)
        assert result.false_confirmations == 0, result.errors


@settings(max_examples=300, deadline=None)
@given(st.sampled_from(NODES), st.sampled_from(list(Intent)), st.integers(0, 2**31))
def test_generated_utterances_read_as_their_intent(node_of, intent: Intent, seed: int) -> None:
    """Negated, questioned, hedged and paraphrased utterances never confirm a node; confirmations do."""
    procedure, node = node_of
    text = surgeon_utterance(node, intent, random.Random(seed))
    reading = read_utterance(text, procedure, node.node_id)
    truth = TRUTH[intent]
    assert reading == ({} if truth is None else {node.node_id: truth}), text
    if intent is not Intent.CONFIRM:
        assert True not in reading.values(), text


VOICE_NODES = [(p, n) for p, n in NODES if Channel.VOICE in n.channels]


@settings(max_examples=60, deadline=None)
@given(
    st.sampled_from(VOICE_NODES),
    st.sampled_from([Intent.DENY, Intent.RETRACT, Intent.BARE_DENY]),
    st.integers(0, 2**31),
)
def test_negation_after_confirmation_revokes(node_of, intent: Intent, seed: int) -> None:
    procedure, node = node_of
    rng = random.Random(seed)
    confirm = VoiceUtterance(surgeon_utterance(node, Intent.CONFIRM, rng), 10.0)
    deny = VoiceUtterance(surgeon_utterance(node, intent, rng), 10.0 + FOCUS_WINDOW_S * 0.5)
    track, delta = apply_evidence(HumanTrack(), (confirm,), procedure)
    assert track.tau(node.node_id) and node.node_id in delta.confirmed
    track, delta = apply_evidence(track, (deny,), procedure)
    assert not track.tau(node.node_id), deny.text
    assert delta.revoked == {node.node_id}
    assert track.node(node.node_id).revocations == 1


def test_negation_revokes_and_dependents_wait(excision) -> None:
    """The paper's gate: "disinfection completed" opens two deliveries; "no, not yet" shuts them again."""
    agent = RoboAssistAgent(excision)
    state = agent.initial_state(start_world(excision))
    say = (VoiceUtterance("the field is ready", 0.5), VoiceUtterance("we're done with the disinfection", 1.0))
    state = agent.step(state, Observations(1.0, evidence=say)).state
    assert state.track.tau("disinfection_completed")
    # A question and a hedge change nothing.
    for text in ("is the disinfection done?", "I think the disinfection is finished"):
        quiet = agent.step(state, Observations(2.0, evidence=(VoiceUtterance(text, 2.0),))).state
        assert (
            quiet.track.tau("disinfection_completed")
            and quiet.track.node("disinfection_completed").revocations == 0
        )
    gated = {t.task_id for t in state.tasks if "disinfection_completed" in state.phi.phi(t.task_id)}
    assert len(gated) == 2  # the instrument and the gauze deliveries
    denial = VoiceUtterance("no, not yet", 3.0)
    track, _ = apply_evidence(state.track, (denial,), excision)
    div = find_divergence(state.tasks, state.phi, track, state.memory, state.world)
    assert div is not None and div.reason is DivergenceReason.DEPENDENCY
    state = agent.step(state, Observations(3.0, evidence=(denial,))).state
    assert not state.track.tau("disinfection_completed")
    state, _, _ = run_until_blocked(agent, state, 3.0, limit=200)
    waiting = [t for t in state.tasks if "disinfection_completed" in state.phi.phi(t.task_id)]
    assert waiting and all(t.status is TaskStatus.PENDING for t in waiting)
    assert all(not state.phi.g(t.task_id, state.track) for t in waiting)
    assert not any(t.status is TaskStatus.COMPLETED and t.task_id in gated for t in state.tasks)
