"""Interaction history H_t: instruction updates, skill invocations, outcomes, planning calls."""

from __future__ import annotations

import time as _time
from dataclasses import dataclass
from typing import Any

from roboassist_vla.planner.memory import RequestUpdate
from roboassist_vla.planner.robot_task import ParamValue, TaskStatus


@dataclass(frozen=True, slots=True)
class InstructionRecord:
    time: float
    update: RequestUpdate


@dataclass(frozen=True, slots=True)
class SkillInvocation:
    time: float
    task_id: str
    skill: str
    params: tuple[tuple[str, ParamValue], ...]
    requirement_id: str | None = None


@dataclass(frozen=True, slots=True)
class SkillOutcome:
    time: float
    task_id: str
    status: TaskStatus
    requirement_id: str | None
    detail: str = ""


@dataclass(frozen=True, slots=True)
class PlanningCall:
    """One task-planning call: what triggered it, where it started, what it cost.

    ``latency_s`` is measured from accepting the trigger to committing the revised queue (wall
    clock); ``input_tokens``/``output_tokens`` are what the planner sent and received (counted
    with the real tokenizer, or read from the LLM server's ``usage``).
    """

    time: float
    method: str
    trigger: str
    k_star: int | None
    retained: int
    regenerated: int
    input_tokens: int
    output_tokens: int
    latency_s: float
    attempts: int = 1
    #: Part of ``input_tokens`` served from the server's prompt cache (the static system prompt).
    cached_input_tokens: int = 0
    #: Pending tasks after the regenerated window kept unchanged (residual replanning's rejoin).
    kept: int = 0

    @property
    def tokens(self) -> int:
        return self.input_tokens + self.output_tokens

    @property
    def uncached_tokens(self) -> int:
        """Tokens the server had to prefill or generate: ``tokens`` minus cached input."""
        return self.tokens - self.cached_input_tokens

    @classmethod
    def failed(
        cls, time: float, method: str, trigger: str, k_star: int | None, failure: Any, started_s: float
    ) -> PlanningCall:
        """A call that ended in a backend failure (``failure`` carries its tokens and attempts):
        nothing retained or regenerated; latency up to now from ``started_s`` (``perf_counter``)."""
        return cls(
            time, method, trigger, k_star, 0, 0, failure.input_tokens, failure.output_tokens,
            _time.perf_counter() - started_s, failure.attempts,
        )  # fmt: skip

    @classmethod
    def succeeded(
        cls, time: float, method: str, trigger: str, k_star: int | None, retained: int, regenerated: int,
        usage: Any, latency_s: float, attempts: int, kept: int = 0,
    ) -> PlanningCall:  # fmt: skip
        """A committed call; ``usage`` carries its input, output and cached input tokens."""
        return cls(
            time, method, trigger, k_star, retained, regenerated, usage.input_tokens, usage.output_tokens,
            latency_s, attempts, usage.cached_input_tokens, kept,
        )  # fmt: skip


HistoryRecord = InstructionRecord | SkillInvocation | SkillOutcome | PlanningCall


def failures(history: tuple[HistoryRecord, ...], requirement_id: str) -> int:
    """Failed skill executions recorded for ``requirement_id``."""
    return sum(
        1
        for h in history
        if isinstance(h, SkillOutcome)
        and h.status is TaskStatus.FAILED
        and h.requirement_id == requirement_id
    )
