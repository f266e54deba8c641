"""Task-level agent of RoboAssist: asymmetric dual-track state, evidence gates, k* residual replanning.

Module map (one concept per file):

    vocabulary            objects, tables, sites, hands — the symbolic vocabulary
    world_state           s_t as ground atoms; literals (p_j) and STRIPS effects (e_j)
    skills                the skill library K: parameters, preconditions, effects, JSON schema
    robot_task            v_j = (k_j, θ_j, σ_j, p_j, e_j) and the status life cycle
    human_track           U_t: u_i = (η_i, c_i, τ_i), evidence records, revocation
    evidence              voice / visual / explicit-confirmation events → evidence records
    gating                φ_t(j) and g_j = ⋀ τ_i (g_j = 1 for φ = ∅)
    workflow_knowledge    procedures.yaml → stages, process nodes, assistance needs
    memory, history       M_t (requirements, request updates) and H_t
    anticipation          needs inferred from the observed and predicted process state
    divergence_point      k*
    residual_replanner    keep R^{<k}, regenerate the suffix, validate, update φ
    plan_validation       nothing reaches the executor unvalidated
    agent_state           C_t's changing part (frozen); AgentConfig
    agent_step            Algorithm 1 as ``RoboAssistAgent.step(state, observations)``
    observations          what the runtime hands in, commands it gets back
    backends/             deterministic (default), OpenAI-compatible LLM, token accounting,
                          prompt (context serialization), error_model (simulated LLM errors),
                          config (``--backend.type=deterministic|llm``)
    baselines/            scripted FSM, reactive agent, FullReplan
    symbolic_episode      fast no-physics episodes and the paper's planning metrics
    scenarios             the paper's experiment families as named episode configs
    latency_model         the explicit planning-time model (or measured wall time)

No MuJoCo or torch imports anywhere in this package.
"""

from roboassist_vla.planner.agent_state import AgentConfig, AgentState, ReplanPolicy
from roboassist_vla.planner.agent_step import RoboAssistAgent, StepResult, agent_step, replay
from roboassist_vla.planner.observations import Dispatch, Interrupt, Observations, TaskFeedback

__all__ = [
    "AgentConfig",
    "AgentState",
    "Dispatch",
    "Interrupt",
    "Observations",
    "ReplanPolicy",
    "RoboAssistAgent",
    "StepResult",
    "TaskFeedback",
    "agent_step",
    "replay",
]
