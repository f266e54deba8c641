"""Baseline mechanics: the FSM's retries and safety-stop branch; the reactive agent's flat context."""

from __future__ import annotations

import subprocess
import sys

from roboassist_vla.planner.baselines.reactive_agent import ReactiveAgent
from roboassist_vla.planner.baselines.scripted_fsm import Phase, ScriptedFSM
from roboassist_vla.planner.evidence import VoiceUtterance
from roboassist_vla.planner.observations import Dispatch, Observations, TaskFeedback
from roboassist_vla.planner.robot_task import TaskStatus
from roboassist_vla.planner.workflow_knowledge import Procedure

from .conftest import start_world


def test_fsm_safety_stop_and_resume(excision: Procedure) -> None:
    fsm = ScriptedFSM(excision)
    state = fsm.initial_state(start_world(excision))
    stopped = fsm.step(state, Observations(0.0, motion_permitted=False))
    assert stopped.commands == () and stopped.state.phase is Phase.SAFETY_STOP
    resumed = fsm.step(stopped.state, Observations(1.0))
    (cmd,) = resumed.commands
    assert isinstance(cmd, Dispatch) and cmd.task.skill == "navigate"
    assert resumed.state.phase is Phase.FETCH


def test_fsm_retries_then_fails(excision: Procedure) -> None:
    fsm = ScriptedFSM(excision)
    result = fsm.step(fsm.initial_state(start_world(excision)), Observations(0.0))
    for attempt in range(fsm.config.max_failures_per_requirement + 1):
        (cmd,) = result.commands
        assert cmd.task.skill == "navigate"
        fb = TaskFeedback(cmd.task.task_id, TaskStatus.FAILED, result.state.world, "skill failed")
        result = fsm.step(result.state, Observations(1.0 + attempt, feedback=(fb,)))
    assert result.state.phase is Phase.FAILED and result.commands == ()
    assert result.state.aborted is not None


def test_reactive_context_is_flat(excision: Procedure) -> None:
    agent = ReactiveAgent(excision)
    result = agent.step(agent.initial_state(start_world(excision)), Observations(0.0))
    assert result.planning and result.commands
    # Evidence is folded into one flag per event, with no provenance and no separate human track.
    result = agent.step(result.state, Observations(1.0, evidence=(VoiceUtterance("field prepared", 1.0),)))
    assert dict(result.state.status) == {"field_prepared": True}
    assert result.planning and result.planning[0].trigger == "relevant_change"  # regenerates on the change
    assert not hasattr(result.state, "track") and not hasattr(result.state, "phi")


def test_planner_imports_no_mujoco_or_torch() -> None:
    code = (
        "import sys, pkgutil, importlib, roboassist_vla.planner as p\n"
        "for m in pkgutil.walk_packages(p.__path__, 'roboassist_vla.planner.'):\n"
        "    importlib.import_module(m.name)\n"
        "import roboassist_vla.eval.statistics\n"
        "bad = [m for m in ('mujoco', 'torch', 'mink') if m in sys.modules]\n"
        "assert not bad, bad\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
