"""FullReplan ablation: RoboAssist with the suffix always starting at the first pending task.

It keeps the dual-track representation, evidence gates, memory and execution history, never
repeats completed tasks and, like RoboAssist, interrupts an executing task only when it is
invalid. The single difference is :func:`~roboassist_vla.planner.residual_replanner.suffix_start`:
every replanning call regenerates *all* pending tasks instead of R^{≥k*}, so FullReplan versus
RoboAssist isolates residual suffix replanning (planning latency and tokens grow with the whole
remaining plan, and the robot waits for each commit).
"""

from __future__ import annotations

from dataclasses import replace

from roboassist_vla.planner.agent_state import AgentConfig, ReplanPolicy
from roboassist_vla.planner.agent_step import RoboAssistAgent
from roboassist_vla.planner.backends.base import PlannerBackend
from roboassist_vla.planner.backends.deterministic import DeterministicBackend
from roboassist_vla.planner.workflow_knowledge import Procedure


def full_replan_agent(
    procedure: Procedure, backend: PlannerBackend | None = None, config: AgentConfig | None = None
) -> RoboAssistAgent:
    """The FullReplan agent over ``procedure`` (same backend and options as RoboAssist)."""
    base = config or AgentConfig()
    return RoboAssistAgent(
        procedure, backend or DeterministicBackend(), replace(base, replanning=ReplanPolicy.FULL)
    )
