"""Inferring assistance needs from the observed and predicted process state.

The observed stage is the number of leading stages whose completion node is confirmed
(τ = 1). The agent predicts that the current stage completes once it has lasted its expected
duration (workflow knowledge); a prediction extends the planning horizon by one stage, so
preparatory tasks can start early, but it adds no evidence. Requirements are anticipated for all
needs of stages ≤ observed + ``anticipation_stages`` (+1 when the current stage is predicted
complete; ``None`` ⇒ every stage of the procedure, the paper's whole-task queue — see
:class:`~roboassist_vla.planner.agent_state.AgentConfig`), and the nodes gating them enter U as
predictions (c = inference).
"""

from __future__ import annotations

from dataclasses import replace

from roboassist_vla.planner.human_track import HumanTrack
from roboassist_vla.planner.memory import Requirement, TaskMemory
from roboassist_vla.planner.workflow_knowledge import Procedure


def observed_stage(procedure: Procedure, confirmed: set[str] | frozenset[str]) -> int:
    """Index of the stage in progress given the set of confirmed completion nodes."""
    k = 0
    for stage in procedure.stages:
        if stage.completion.node_id not in confirmed:
            break
        k += 1
    return k


def update_stage(
    memory: TaskMemory, stage: int, time: float, delivered_now: frozenset[str] = frozenset()
) -> TaskMemory:
    """M with the observed stage; the stage is taken to start once its predecessor is confirmed
    complete *and* the predecessor's needs are delivered (the surgeon waits for them)."""
    if stage != memory.stage_index:
        return replace(memory, stage_index=stage, stage_since=time)
    earlier = {r.req_id for r in memory.requirements if r.stage_index < stage}
    if delivered_now & earlier:
        return replace(memory, stage_since=time)
    return memory


def stage_of(procedure: Procedure, objects: tuple[str, ...]) -> int:
    """Latest stage in which one of ``objects`` is needed (-1 if none is)."""
    return max((n.stage_index for n in procedure.needs if n.obj in objects), default=-1)


def horizon(procedure: Procedure, memory: TaskMemory, time: float, lookahead: int | None) -> int:
    """Last stage index whose needs are anticipated now (``lookahead=None`` ⇒ the last stage).
    ``time`` in seconds on the episode clock."""
    last = len(procedure.stages) - 1
    stage = memory.stage_index
    if stage > last or lookahead is None:
        return last
    predicted_done = time - memory.stage_since >= procedure.stages[stage].expected_duration_s
    return min(last, stage + lookahead + int(predicted_done))


def anticipate(
    procedure: Procedure, memory: TaskMemory, track: HumanTrack, last: int
) -> tuple[TaskMemory, HumanTrack]:
    """M and U with requirements and predicted gating nodes for every need of stages ≤ ``last``."""
    known = {r.req_id for r in memory.requirements}
    for need in procedure.needs:
        if need.stage_index > last or need.need_id in known:
            continue
        if memory.by_object(need.obj) is not None:
            continue
        memory = memory.with_requirement(Requirement.from_need(need))
        for node_id in need.gated_by:
            if track.get(node_id) is None:
                track = track.predict(procedure.node_template(node_id))
    for stage in procedure.stages[: last + 1]:
        if track.get(stage.completion.node_id) is None:
            track = track.predict(procedure.node_template(stage.completion.node_id))
    return memory, track
