"""Simulated planner errors: an optional, seeded per-generated-task error model (off by default).

The paper's argument for residual replanning is partly that regenerating more tasks gives an LLM
more chances to err. The deterministic backend never errs, so this wrapper adds the cost of errors
to any backend, identically for every method:

* every task of a generated plan is wrong independently with probability ``p_task``, so a plan of
  n tasks is rejected by validation with probability 1 − (1 − p_task)^n;
* a rejected attempt costs what it costs the LLM backend: its input tokens and its reply's output
  tokens (the wrong reply is taken to be as long as the right one), and the retry's prompt grows by
  that reply and the rejection message (:func:`~roboassist_vla.planner.backends.prompt.rejection_message`),
  exactly the message sequence :class:`~roboassist_vla.planner.backends.llm_openai.OpenAIChatBackend`
  sends; on a prefix-caching server the previous attempt's prompt is a cached prefix of the retry;
* after ``max_attempts`` rejected attempts the call fails with
  :class:`~roboassist_vla.planner.exceptions.BackendFailure` (the agent then aborts the trial);
* the draws are a pure function of (``seed``, the request's messages, the attempt number), so a run
  stays replayable from its observation log, and two methods that send the same request meet the
  same errors (common random numbers).

The latency model charges one ``overhead_s`` per attempt (``PlanningCall.attempts``).
"""

from __future__ import annotations

import hashlib
import random
from dataclasses import dataclass

from roboassist_vla.planner.backends.base import PlannerBackend, PlanRequest, PlanResult
from roboassist_vla.planner.backends.prompt import build_messages, compact_json, plan_json, rejection_message
from roboassist_vla.planner.backends.tokens import TokenCounter, TokenUsage
from roboassist_vla.planner.exceptions import BackendFailure, PlanValidationError


@dataclass(frozen=True)
class PlannerErrorModel:
    """Per-generated-task error probability and retry bound (draccus: ``--planner_error.p_task=0.03``)."""

    #: Probability that one generated task is wrong (0 ⇒ the model is off).
    p_task: float = 0.0
    #: Attempts per planning call before it fails (the LLM backend's ``max_attempts``).
    max_attempts: int = 3
    seed: int = 0

    def __post_init__(self) -> None:
        if not 0.0 <= self.p_task < 1.0:
            raise ValueError(f"planner_error.p_task={self.p_task} must be in [0, 1)")
        if self.max_attempts < 1:
            raise ValueError(f"planner_error.max_attempts={self.max_attempts} must be ≥ 1")

    @property
    def enabled(self) -> bool:
        return self.p_task > 0.0


class ErrorInjectingBackend:
    """``inner``'s plans, each attempt rejected with the error model's probability (see module doc)."""

    def __init__(self, inner: PlannerBackend, model: PlannerErrorModel, encoding: str = "o200k_base") -> None:
        self.inner = inner
        self.model = model
        self.counter = TokenCounter(encoding)
        self.name = f"{inner.name}+errors(p_task={model.p_task})"

    def _first_wrong(self, digest: str, attempt: int, n_tasks: int) -> int | None:
        rng = random.Random(f"{self.model.seed}:{digest}:{attempt}")
        return next((i for i in range(n_tasks) if rng.random() < self.model.p_task), None)

    def plan(self, request: PlanRequest) -> PlanResult:
        result = self.inner.plan(request)
        first = self.inner.account(request, result)
        messages = build_messages(request)
        digest = hashlib.sha256(compact_json(messages).encode()).hexdigest()
        reply = {"role": "assistant", "content": plan_json(result.tasks, result.blocked)}
        usage, errors = TokenUsage(), []
        attempt_usage, prompt = first, messages
        for attempt in range(1, self.model.max_attempts + 1):
            usage = usage + attempt_usage
            wrong = self._first_wrong(digest, attempt, len(result.tasks))
            if wrong is None:
                return PlanResult(result.tasks, usage, result.blocked, attempt)
            error = PlanValidationError(wrong, "skill", f"{result.tasks[wrong].skill} precondition fails")
            errors.append(str(error))
            cached = attempt_usage.input_tokens  # the previous prompt is a prefix of the retry's
            prompt = [*prompt, reply, rejection_message(error)]
            attempt_usage = TokenUsage(self.counter.count_messages(prompt), first.output_tokens, cached)
        raise BackendFailure(
            self.name, self.model.max_attempts, errors, usage.input_tokens, usage.output_tokens
        )

    def account(self, request: PlanRequest, result: PlanResult) -> TokenUsage:
        return result.usage if result.usage is not None else self.inner.account(request, result)
