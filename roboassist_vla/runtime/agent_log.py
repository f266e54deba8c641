"""The agent's inputs and outputs as JSON lines, and back: a deployment's decisions replay from it.

Line 1 is the header (method, procedure id and its needs, the initial world and time); every further
line is one decision cycle: the :class:`~roboassist_vla.planner.observations.Observations` handed
to the agent and the commands it returned (plus the planning calls' tokens and latency, which a
replay does not compare: they are measurements). :func:`read_log` rebuilds the observations exactly
(floats round-trip through JSON's repr), so ``replay(agent, agent.initial_state(world, t0), log)``
reproduces the commands of a deterministic backend bit for bit.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import IO, Any

from roboassist_vla.planner.evidence import EvidenceEvent, ExplicitConfirmation, VisualEvent, VoiceUtterance
from roboassist_vla.planner.history import PlanningCall
from roboassist_vla.planner.human_track import Channel
from roboassist_vla.planner.memory import AddRequest, CancelRequest, OrderUpdate, RequestUpdate
from roboassist_vla.planner.observations import Dispatch, ExecutorCommand, Observations, TaskFeedback
from roboassist_vla.planner.robot_task import TaskStatus
from roboassist_vla.planner.workflow_knowledge import DeliveryMode
from roboassist_vla.planner.world_state import WorldState


def world_json(world: WorldState | None) -> list[list[str]] | None:
    return None if world is None else sorted(list(a) for a in world.atoms)


def world_of(atoms: list[list[str]] | None) -> WorldState | None:
    return None if atoms is None else WorldState(frozenset(tuple(a) for a in atoms))


def evidence_json(event: EvidenceEvent) -> dict[str, Any]:
    if isinstance(event, VoiceUtterance):
        return {"voice": event.text, "time": event.time}
    if isinstance(event, VisualEvent):
        return {"visual": event.label, "affirms": event.affirms, "time": event.time}
    return {
        "confirm": event.node_id,
        "affirms": event.affirms,
        "time": event.time,
        "channel": event.channel.value,
    }


def evidence_of(d: dict[str, Any]) -> EvidenceEvent:
    if "voice" in d:
        return VoiceUtterance(d["voice"], d["time"])
    if "visual" in d:
        return VisualEvent(d["visual"], d["affirms"], d["time"])
    return ExplicitConfirmation(d["confirm"], d["affirms"], d["time"], Channel(d["channel"]))


def update_json(update: RequestUpdate) -> dict[str, Any]:
    if isinstance(update, OrderUpdate):
        return {"order": list(update.order), "time": update.time}
    if isinstance(update, CancelRequest):
        return {"cancel": update.obj, "time": update.time}
    return {
        "add": update.obj,
        "mode": update.mode.value,
        "gated_by": list(update.gated_by),
        "time": update.time,
    }


def update_of(d: dict[str, Any]) -> RequestUpdate:
    if "order" in d:
        return OrderUpdate(tuple(d["order"]), d["time"])
    if "cancel" in d:
        return CancelRequest(d["cancel"], d["time"])
    return AddRequest(d["add"], DeliveryMode(d["mode"]), tuple(d["gated_by"]), d["time"])


def observations_json(obs: Observations) -> dict[str, Any]:
    return {
        "time": obs.time,
        "evidence": [evidence_json(e) for e in obs.evidence],
        "updates": [update_json(u) for u in obs.updates],
        "feedback": [
            {"task": f.task_id, "status": f.status.value, "world": world_json(f.world), "detail": f.detail}
            for f in obs.feedback
        ],
        "world": world_json(obs.world),
        "executor_idle": obs.executor_idle,
        "motion_permitted": obs.motion_permitted,
    }


def observations_of(d: dict[str, Any]) -> Observations:
    return Observations(
        d["time"],
        tuple(evidence_of(e) for e in d["evidence"]),
        tuple(update_of(u) for u in d["updates"]),
        tuple(
            TaskFeedback(f["task"], TaskStatus(f["status"]), world_of(f["world"]), f["detail"])
            for f in d["feedback"]
        ),
        world_of(d["world"]),
        d["executor_idle"],
        d["motion_permitted"],
    )


def command_json(command: ExecutorCommand) -> dict[str, Any]:
    if isinstance(command, Dispatch):
        return {"dispatch": command.task.to_json()}
    return {"interrupt": command.task_id, "reason": command.reason}


def planning_json(call: PlanningCall) -> dict[str, Any]:
    return {"trigger": call.trigger, "tokens": call.tokens, "latency_s": call.latency_s,
            "regenerated": call.regenerated}  # fmt: skip


class AgentLog:
    """Writes the JSONL log to ``path`` (flushed per line, so a crashed run keeps what it decided)."""

    def __init__(self, path: Path) -> None:
        self.path = path
        path.parent.mkdir(parents=True, exist_ok=True)
        self._f: IO[str] = path.open("w")

    def header(
        self, method: str, procedure: str, needs: Iterable[str], world: WorldState, time: float
    ) -> None:
        self._write({"method": method, "procedure": procedure, "needs": list(needs),
                     "world": world_json(world), "time": time})  # fmt: skip

    def cycle(
        self, obs: Observations, commands: Iterable[ExecutorCommand], planning: Iterable[PlanningCall]
    ) -> None:
        self._write({"obs": observations_json(obs), "commands": [command_json(c) for c in commands],
                     "planning": [planning_json(c) for c in planning]})  # fmt: skip

    def _write(self, record: dict[str, Any]) -> None:
        self._f.write(json.dumps(record, ensure_ascii=False) + "\n")
        self._f.flush()

    def close(self) -> None:
        self._f.close()


def read_log(path: Path) -> tuple[dict[str, Any], list[Observations], list[list[dict[str, Any]]]]:
    """(header, observations per cycle, logged commands per cycle) of a log file."""
    lines: Iterator[str] = iter(path.read_text().splitlines())
    header = json.loads(next(lines))
    header["world"] = world_of(header["world"])
    observations, commands = [], []
    for line in lines:
        record = json.loads(line)
        observations.append(observations_of(record["obs"]))
        commands.append(record["commands"])
    return header, observations, commands
