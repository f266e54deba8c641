"""The anticipation horizon (``AgentConfig.anticipation_stages``), applied alike by every planner."""

from __future__ import annotations

import pytest

from roboassist_vla.planner.agent_state import AgentConfig
from roboassist_vla.planner.agent_step import RoboAssistAgent
from roboassist_vla.planner.baselines.full_replan import full_replan_agent
from roboassist_vla.planner.baselines.reactive_agent import ReactiveAgent
from roboassist_vla.planner.observations import Observations
from roboassist_vla.planner.robot_task import TaskRole
from roboassist_vla.planner.workflow_knowledge import Procedure, default_workflow

from .conftest import start_world

AGENTS = {
    "residual": lambda p, cfg: RoboAssistAgent(p, config=cfg),
    "full": lambda p, cfg: full_replan_agent(p, config=cfg),
    "reactive": lambda p, cfg: ReactiveAgent(p, config=cfg),
}


def first_plan(procedure: Procedure, method: str, horizon: int | None) -> tuple:
    """The queue committed by the first decision cycle: (skill, params, role, requirement) per task."""
    agent = AGENTS[method](procedure, AgentConfig(anticipation_stages=horizon))
    state = agent.step(agent.initial_state(start_world(procedure)), Observations(0.0)).state
    return tuple((t.skill, t.params, t.role, t.requirement_id) for t in state.tasks)


def deliveries(plan: tuple) -> list[str]:
    return [req for _, _, role, req in plan if role is TaskRole.DELIVER]


@pytest.mark.parametrize("method", list(AGENTS))
@pytest.mark.parametrize("procedure_id", [p.procedure_id for p in default_workflow().procedures])
def test_none_equals_a_horizon_covering_the_procedure(method: str, procedure_id: str) -> None:
    procedure = default_workflow().procedure(procedure_id)
    whole = first_plan(procedure, method, None)
    assert whole == first_plan(procedure, method, len(procedure.stages))
    assert whole == first_plan(procedure, method, len(procedure.stages) + 3)
    # The whole procedure is queued: one delivery per need of the workflow.
    assert sorted(deliveries(whole)) == sorted(n.need_id for n in procedure.needs)


@pytest.mark.parametrize("method", list(AGENTS))
def test_a_smaller_horizon_plans_fewer_tasks(method: str) -> None:
    procedure = max(default_workflow().procedures, key=lambda p: len(p.stages))
    sizes = [len(first_plan(procedure, method, h)) for h in (0, 1, None)]
    assert sizes[0] < sizes[1] < sizes[2], sizes
    assert len(deliveries(first_plan(procedure, method, 0))) < len(procedure.needs)


def test_negative_horizon_is_rejected_naming_the_field() -> None:
    with pytest.raises(ValueError, match="anticipation_stages"):
        AgentConfig(anticipation_stages=-1)
