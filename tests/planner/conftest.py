"""Shared builders for the planner tests."""

from __future__ import annotations

import pytest

from roboassist_vla.planner.agent_step import RoboAssistAgent, StepResult
from roboassist_vla.planner.observations import Dispatch, Observations, TaskFeedback
from roboassist_vla.planner.robot_task import TaskStatus
from roboassist_vla.planner.workflow_knowledge import Procedure, default_workflow
from roboassist_vla.planner.world_state import WorldState


@pytest.fixture
def excision() -> Procedure:
    return default_workflow().procedure("minor_excision")


def start_world(procedure: Procedure, robot: str = "standby") -> WorldState:
    return WorldState.from_layout(robot, procedure.initial_object_sites())


def complete(
    result: StepResult, time: float, world: WorldState | None = None
) -> tuple[Observations, WorldState]:
    """Executor feedback completing the task dispatched in ``result`` (and the resulting state)."""
    (cmd,) = [c for c in result.commands if isinstance(c, Dispatch)]
    base = world if world is not None else result.state.world
    new_world = base.apply(cmd.task.effect)
    return Observations(
        time, feedback=(TaskFeedback(cmd.task.task_id, TaskStatus.COMPLETED, new_world),)
    ), new_world


def run_until_blocked(agent: RoboAssistAgent, state, time: float = 0.0, limit: int = 50):
    """Step the agent, completing each executing task, until nothing runs; returns (state, time, results)."""
    results = []
    for _ in range(limit):
        running = state.executing
        time += 1.0
        if running is None:
            result = agent.step(state, Observations(time))
        else:
            world = state.world.apply(running.effect)
            fb = TaskFeedback(running.task_id, TaskStatus.COMPLETED, world)
            result = agent.step(state, Observations(time, feedback=(fb,)))
        results.append(result)
        state = result.state
        if state.executing is None:
            break
    return state, time, results
