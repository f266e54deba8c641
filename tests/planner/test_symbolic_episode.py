"""Symbolic episodes: seeded, comparable across methods, and the baselines' structural limits."""

from __future__ import annotations

from dataclasses import dataclass, field

import pytest

from roboassist_vla.planner.agent_state import AgentConfig, ReplanPolicy
from roboassist_vla.planner.agent_step import RoboAssistAgent, replay
from roboassist_vla.planner.baselines.full_replan import full_replan_agent
from roboassist_vla.planner.baselines.reactive_agent import ReactiveAgent
from roboassist_vla.planner.baselines.scripted_fsm import ScriptedFSM
from roboassist_vla.planner.observations import Dispatch, Observations
from roboassist_vla.planner.skills import default_skill_library
from roboassist_vla.planner.symbolic_episode import SymbolicEpisodeConfig, draw_episode, run_episode
from roboassist_vla.planner.workflow_knowledge import default_workflow

WF = default_workflow()
CLEAN = SymbolicEpisodeConfig(
    order_update=False,
    p_false_positive=0.0,
    p_relocation=0.0,
    p_overrun=0.0,
    p_voice=1.0,
    p_visual=1.0,
    navigate_success=1.0,
    grasp_success=1.0,
    place_success=1.0,
    handover_success=1.0,
    budget_per_need_s=60.0,
)


DEFAULT = SymbolicEpisodeConfig()


def _run(factory, seed: int, config: SymbolicEpisodeConfig = DEFAULT):
    spec = draw_episode(seed, config, WF)
    return run_episode(factory(spec.procedure), seed, config, WF)


def test_same_seed_same_episode() -> None:
    config = SymbolicEpisodeConfig()
    assert draw_episode(7, config, WF) == draw_episode(7, config, WF)
    assert draw_episode(7, config, WF) != draw_episode(8, config, WF)
    a, b = _run(RoboAssistAgent, 7), _run(RoboAssistAgent, 7)
    assert (a.success, a.deliveries, a.end_time, a.post_update_tokens) == (
        b.success,
        b.deliveries,
        b.end_time,
        b.post_update_tokens,
    )


@pytest.mark.parametrize("factory", [RoboAssistAgent, full_replan_agent, ReactiveAgent, ScriptedFSM])
@pytest.mark.parametrize("procedure", WF.ids)
def test_every_method_succeeds_without_disturbances(factory, procedure: str) -> None:
    config = SymbolicEpisodeConfig(**{**CLEAN.__dict__, "procedure_id": procedure})
    result = _run(factory, 1, config)
    assert result.success, result.failure
    assert result.deliveries == tuple(n.need_id for n in WF.procedure(procedure).needs)


def test_fsm_cannot_follow_an_order_update() -> None:
    # No transition exists for instruction updates: the script's order is delivered regardless.
    config = SymbolicEpisodeConfig(**{**CLEAN.__dict__, "order_update": True})
    for seed in range(5):
        fsm, ours = _run(ScriptedFSM, seed, config), _run(RoboAssistAgent, seed, config)
        assert ours.success, ours.failure
        if fsm.update_time is not None:
            assert not fsm.success and "order violated" in fsm.failure


def test_reactive_acts_on_predictions_when_the_surgeon_overruns() -> None:
    # Overruns without timely evidence: the flat context's overdue prediction opens deliveries early,
    # while RoboAssist's gates wait for evidence (a prediction never satisfies τ).
    config = SymbolicEpisodeConfig(**{**CLEAN.__dict__, "p_overrun": 1.0, "overrun_fraction": (0.6, 0.9)})
    reactive = [_run(ReactiveAgent, s, config) for s in range(6)]
    ours = [_run(RoboAssistAgent, s, config) for s in range(6)]
    assert all(r.success for r in ours), [r.failure for r in ours]
    assert any("unplanned assistance" in r.failure for r in reactive)


def test_false_detection_is_revoked_before_the_handover_completes() -> None:
    config = SymbolicEpisodeConfig(
        **{**CLEAN.__dict__, "p_false_positive": 1.0, "contradiction_delay_s": (0.5, 1.0)}
    )
    ours = [_run(RoboAssistAgent, s, config) for s in range(6)]
    fsm = [_run(ScriptedFSM, s, config) for s in range(6)]
    assert all(r.success for r in ours), [r.failure for r in ours]
    assert sum("unplanned assistance" in r.failure for r in fsm) >= 3  # a seen trigger stays latched


def test_metrics_cover_the_update() -> None:
    results = [_run(RoboAssistAgent, s) for s in range(20)]
    updated = [r for r in results if r.update_time is not None]
    assert updated
    for r in updated:
        assert r.post_update_calls >= 1 and r.post_update_tokens > 0
        # Measured in wall seconds around the replanning only (a few ms; bench/planner.py reports it):
        # the bound catches a wrong unit or a wrong span, not speed (0.05 s failed under load).
        assert r.update_latency_s is not None and 0 < r.update_latency_s < 1.0
        assert r.update_latency_model_s is not None and r.update_latency_model_s > 0
        pre = sum(c.tokens for c in r.planning_calls if c.time < r.update_time)
        assert r.post_update_tokens + pre == sum(c.tokens for c in r.planning_calls)


@dataclass
class Recorder:
    agent: RoboAssistAgent
    log: list[Observations] = field(default_factory=list)
    commands: list[tuple] = field(default_factory=list)
    first: object = None
    last: object = None

    @property
    def method(self) -> str:
        return self.agent.method

    def initial_state(self, world, time: float = 0.0):
        self.first = self.agent.initial_state(world, time)
        return self.first

    def step(self, state, obs):
        result = self.agent.step(state, obs)
        self.log.append(obs)
        self.commands.append(result.commands)
        self.last = result.state
        return result


def test_agent_is_replayable_from_its_observation_log() -> None:
    spec = draw_episode(3, SymbolicEpisodeConfig(), WF)
    recorder = Recorder(RoboAssistAgent(spec.procedure))
    run_episode(recorder, 3, SymbolicEpisodeConfig(), WF)
    final, results = replay(RoboAssistAgent(spec.procedure), recorder.first, recorder.log)
    assert [r.commands for r in results] == recorder.commands
    strip = lambda s: (s.tasks, s.phi, s.track, s.memory, s.world)  # noqa: E731 (latencies differ)
    assert strip(final) == strip(recorder.last)


@dataclass
class _Dispatches:
    """Records every task a method dispatches (the method itself is unchanged)."""

    method: object
    tasks: list = field(default_factory=list)

    def __getattr__(self, name: str):
        return getattr(self.method, name)

    def step(self, state, obs: Observations):
        result = self.method.step(state, obs)
        self.tasks += [c.task for c in result.commands if isinstance(c, Dispatch)]
        return result


@pytest.mark.parametrize("policy", [ReplanPolicy.RESIDUAL, ReplanPolicy.FULL, "reactive"])
@pytest.mark.parametrize("seed", [2, 4, 6])  # seeds where the two-handed default plans a left-hand task
def test_a_one_handed_robot_is_planned_with_that_hand_only(policy, seed: int) -> None:
    # A deployment whose experts drive only the right arm gives the planner only that hand: no task
    # names the left hand, and RoboAssist and FullReplan still complete the episode, one object in the
    # hand at a time (the Reactive baseline fails some of these disturbed episodes with both hands).
    spec = draw_episode(seed, DEFAULT, WF)
    both = _Dispatches(RoboAssistAgent(spec.procedure))
    run_episode(both, seed, DEFAULT, WF)
    assert "left" in {dict(t.params).get("hand") for t in both.tasks}  # the case this test is about
    right_only = default_skill_library(hands=("right",))
    if policy == "reactive":
        agent = ReactiveAgent(spec.procedure, skills=right_only)
    else:
        agent = RoboAssistAgent(spec.procedure, config=AgentConfig(replanning=policy), skills=right_only)
    method = _Dispatches(agent)
    result = run_episode(method, seed, DEFAULT, WF)
    assert result.success or policy == "reactive", result.failure
    hands = {dict(t.params).get("hand") for t in method.tasks} - {None}
    assert hands == {"right"}, hands


def test_a_skill_library_without_a_hand_is_refused() -> None:
    with pytest.raises(ValueError, match="hands"):
        default_skill_library(hands=())
    with pytest.raises(ValueError, match="hands"):
        default_skill_library(hands=("third",))
