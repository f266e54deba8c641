"""The planning-time model: how long the runtime waits for one planning call.

No LLM is reachable here, so the symbolic benchmark charges each planning call a *modeled* time,
stated explicitly and configurable (``--latency.*`` flags of ``roboassist plan-bench``):

    t_call = attempts · overhead_s + prefilled_input_tokens / prefill_tokens_per_s
             + output_tokens / decode_tokens_per_s

* ``overhead_s`` — per request: network round trip, queueing, scheduling (once per attempt, so a
  rejected-and-retried plan pays it again);
* prefill — every input token is processed at ``prefill_tokens_per_s``; with ``prompt_cache`` the
  input a prefix-caching server serves from its cache (``PlanningCall.cached_input_tokens``) is
  not prefilled;
* decode — output tokens are generated one after another at ``decode_tokens_per_s``.

The defaults (0.3 s, 5000 tok/s, 150 tok/s) describe one assumed serving setup; they are not fitted
to the paper's measurements. With a real LLM backend, ``source="measured"`` charges the measured
wall time of each call (``PlanningCall.latency_s``: HTTP round trips, retries and validation)
instead of the model. Replanning latency for a request update is then, as the paper defines it,
the time from accepting the update to committing the revised queue: the sum of t_call over the
planning calls of the committing cycle plus any wait for the executor to interrupt a task.
"""

from __future__ import annotations

from dataclasses import dataclass

from roboassist_vla.planner.history import PlanningCall

LATENCY_SOURCES = ("model", "measured")


@dataclass(frozen=True)
class LLMLatencyModel:
    """Seconds the runtime waits for a planning call (draccus: ``--latency.decode_tokens_per_s=60``)."""

    #: ``model``: the formula above; ``measured``: the call's measured wall time (real LLM backends).
    source: str = "model"
    overhead_s: float = 0.3
    prefill_tokens_per_s: float = 5000.0
    decode_tokens_per_s: float = 150.0
    #: Prefix-caching server: cached input tokens cost no prefill time. Off by default.
    prompt_cache: bool = False

    def __post_init__(self) -> None:
        if self.source not in LATENCY_SOURCES:
            raise ValueError(f"latency.source={self.source!r} must be one of {list(LATENCY_SOURCES)}")
        if self.overhead_s < 0:
            raise ValueError(f"latency.overhead_s={self.overhead_s} must be ≥ 0")
        for name in ("prefill_tokens_per_s", "decode_tokens_per_s"):
            if getattr(self, name) <= 0:
                raise ValueError(f"latency.{name}={getattr(self, name)} must be > 0")

    def call_time(self, call: PlanningCall) -> float:
        """Seconds the runtime waits for ``call`` (all its attempts)."""
        if self.source == "measured":
            return call.latency_s
        prefill = call.input_tokens - (call.cached_input_tokens if self.prompt_cache else 0)
        return (
            max(call.attempts, 1) * self.overhead_s
            + prefill / self.prefill_tokens_per_s
            + call.output_tokens / self.decode_tokens_per_s
        )

    def describe(self) -> str:
        if self.source == "measured":
            return "measured wall time of each planning call"
        cache = "cached input not prefilled" if self.prompt_cache else "every input token prefilled"
        return (
            f"modeled: attempts x {self.overhead_s} s + input/{self.prefill_tokens_per_s:.0f} tok/s "
            f"+ output/{self.decode_tokens_per_s:.0f} tok/s ({cache})"
        )
