"""Cascade L2 backend: a fast monitor judges every tick, the VLM adds its slower semantic veto.

``assess(frames, state)`` each L2 tick:

1. the *fast* monitor (geometric on the privileged state, or learned on the frames) judges this
   observation: its risk is the answer at once, so a slow VLM never hides a fast hazard;
2. the VLM (:class:`~roboassist_vla.safety.monitors.vlm.VLMMonitor`, asynchronous) is polled: an
   answer that arrived replaces the standing VLM verdict; a timeout is a risk verdict. When no
   request is in flight and ``vlm_period_s`` has passed since the last submission, this tick's frames
   are submitted (non-blocking);
3. the answer is risk when the fast monitor says risk, or the standing VLM verdict is risk (a
   semantic risk holds until a later VLM answer says safe); else safe.

Before the VLM's first answer there is no VLM verdict and the fast monitor alone decides: the fast
monitor is the layer that must catch every hazard in time (it is held to the 100 ms response), the
VLM adds vetoes it could not see (a scene the capsules or the CNN do not model), never permission.

The answer carries the fast monitor's ``observed_at_s`` (this observation), so the handover regulator's
freshness rule applies to it as to the fast monitor alone; ``reason`` names both parts.
"""

from __future__ import annotations

import math

from roboassist_vla.safety.exceptions import InvalidConfigError, InvalidSignalError
from roboassist_vla.safety.interaction_monitor import (
    Assessment,
    Frames,
    InteractionMonitor,
    InteractionState,
    Label,
)
from roboassist_vla.safety.monitors.vlm import VLMMonitor


class CascadeMonitor(InteractionMonitor):
    """``fast`` every tick plus ``vlm`` at its own rate (module docstring); ``vlm_period_s`` (s, on the
    frames' clock) is the shortest time between two VLM submissions (0: as often as it answers)."""

    name = "cascade"

    def __init__(self, fast: InteractionMonitor, vlm: VLMMonitor, vlm_period_s: float = 0.0) -> None:
        if not (isinstance(vlm_period_s, (int, float)) and 0.0 <= vlm_period_s < math.inf):
            raise InvalidConfigError("CascadeMonitor", "vlm_period_s", vlm_period_s, ">= 0 and finite")
        self.fast, self.vlm, self.vlm_period_s = fast, vlm, float(vlm_period_s)
        self.name = f"cascade({fast.name}+{vlm.name})"
        self.reset()

    def reset(self) -> None:
        """Forget the standing VLM verdict (a new handover starts with none)."""
        self.verdict: Assessment | None = None
        self.vlm_answers = 0
        self._last_submit_s = -math.inf

    def _poll_vlm(self, frames: Frames) -> None:
        answer = self.vlm.poll()
        if answer is not None:
            self.verdict = answer
            self.vlm_answers += 1
        due = frames.timestamp_s - self._last_submit_s >= self.vlm_period_s
        if due and self.vlm.submit(frames):
            self._last_submit_s = frames.timestamp_s

    def assess(self, frames: Frames | None, state: InteractionState | None) -> Assessment:
        if frames is None:
            raise InvalidSignalError("frames", "the cascade's VLM judges camera frames; got None")
        fast = self.fast.assess(frames, state)
        self._poll_vlm(frames)
        vlm = self.verdict
        vlm_risk = vlm is not None and vlm.label is Label.RISK
        label = Label.RISK if fast.label is Label.RISK or vlm_risk else Label.SAFE
        vlm_text = (
            "no answer yet"
            if vlm is None
            else f"{vlm.label.value} ({vlm.reason}, judged {vlm.observed_at_s:.2f} s)"
        )
        if label is Label.SAFE:
            confidence = fast.confidence if vlm is None else min(fast.confidence, vlm.confidence)
        else:
            confidence = fast.confidence if fast.label is Label.RISK else vlm.confidence  # type: ignore[union-attr]
        reason = f"{fast.source}: {fast.label.value} ({fast.reason}); vlm: {vlm_text}"
        return Assessment(label, confidence, fast.latency_s, fast.observed_at_s, self.name, reason)
