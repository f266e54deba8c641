"""L2 handover regulator: interrupt on risk, avoid, resume only after K fresh safe assessments.

States (:class:`HandoverMode`):

* ``PAUSED`` — nominal handover motion blocked, arm held still. Initial state, and the state after
  the monitor has been silent for longer than ``max_assessment_age_s`` while nominal: absence of
  evidence of risk is not evidence of safety.
* ``NOMINAL`` — nominal handover motion passes.
* ``AVOIDING`` — entered on any risk assessment; the hand retreats along the separation direction
  at ``avoidance_speed_mps`` until the separation reaches ``clear_separation_m``, then holds.

Transitions, per call ``step(now_s, assessment, proximity)``:

1. a *risk* assessment (fresh or not: a risk is never discarded) ⇒ AVOIDING, safe streak := 0;
2. a *fresh safe* assessment ⇒ safe streak += 1, where fresh means observed after every assessment
   already used (``observed_at_s`` strictly increasing — the same judgement delivered twice counts
   once) and 0 ≤ now_s − observed_at_s ≤ ``max_assessment_age_s``; a safe that is not fresh is
   ignored (it neither counts nor resets);
3. PAUSED or AVOIDING with safe streak ≥ K ⇒ NOMINAL;
4. NOMINAL with no fresh safe observed within ``max_assessment_age_s`` of now ⇒ PAUSED, streak := 0.

Times are seconds on the runtime's clock (the clock of the frames' timestamps).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

import numpy as np

from roboassist_vla.safety.config import HandoverConfig
from roboassist_vla.safety.exceptions import InvalidSignalError
from roboassist_vla.safety.interaction_monitor import Assessment, Label
from roboassist_vla.safety.monitors.geometric import Proximity


class HandoverMode(Enum):
    PAUSED = "paused"
    NOMINAL = "nominal"
    AVOIDING = "avoiding"


_HOLD_ARM = np.zeros(3)
_HOLD_ARM.flags.writeable = False


@dataclass(frozen=True, eq=False)
class HandoverDecision:
    """L2's verdict for one tick; unless NOMINAL, ``ee_velocity`` (world, m/s) replaces nominal arm motion."""

    timestamp_s: float
    mode: HandoverMode
    ee_velocity: np.ndarray | None
    safe_streak: int
    reason: str

    @property
    def allows_nominal(self) -> bool:
        return self.mode is HandoverMode.NOMINAL


class HandoverRegulator:
    """The state machine of the module docstring."""

    def __init__(self, cfg: HandoverConfig | None = None) -> None:
        self.cfg = cfg or HandoverConfig()
        self.reset()

    def reset(self) -> None:
        """Back to PAUSED with no history (call at the start of each handover)."""
        self.mode = HandoverMode.PAUSED
        self.safe_streak = 0
        self._last_used_s = -math.inf
        self._last_fresh_safe_s = -math.inf
        self._last_now_s = -math.inf

    def is_fresh(self, assessment: Assessment, now_s: float) -> bool:
        age = now_s - assessment.observed_at_s
        return assessment.observed_at_s > self._last_used_s and 0.0 <= age <= self.cfg.max_assessment_age_s

    def step(
        self, now_s: float, assessment: Assessment | None, proximity: Proximity | None = None
    ) -> HandoverDecision:
        """Advance one tick; ``proximity`` (from the geometric state or a body tracker) steers avoidance."""
        if not now_s >= self._last_now_s:
            raise InvalidSignalError(
                "now_s", f"{now_s!r} is earlier than the previous tick {self._last_now_s!r}"
            )
        self._last_now_s = now_s
        reason = self._consume(now_s, assessment)
        k = self.cfg.resume_after_safe
        if self.mode is not HandoverMode.NOMINAL and self.safe_streak >= k:
            self.mode = HandoverMode.NOMINAL
            reason = f"resumed after {self.safe_streak} consecutive fresh safe assessments (K = {k})"
        elif (
            self.mode is HandoverMode.NOMINAL
            and now_s - self._last_fresh_safe_s > self.cfg.max_assessment_age_s
        ):
            self.mode, self.safe_streak = HandoverMode.PAUSED, 0
            reason = f"paused: no fresh assessment for > {self.cfg.max_assessment_age_s} s"
        return HandoverDecision(
            now_s,
            self.mode,
            self._arm_velocity(proximity),
            self.safe_streak,
            reason or self._why_not(proximity),
        )

    def _consume(self, now_s: float, assessment: Assessment | None) -> str:
        if assessment is None:
            return ""
        if assessment.label is Label.RISK:
            self.mode, self.safe_streak = HandoverMode.AVOIDING, 0
            self._last_used_s = max(self._last_used_s, assessment.observed_at_s)
            return f"risk ({assessment.source}: {assessment.reason})"
        if self.is_fresh(assessment, now_s):
            self.safe_streak += 1
            self._last_used_s = self._last_fresh_safe_s = assessment.observed_at_s
            return ""
        return f"ignored stale or repeated safe assessment observed at {assessment.observed_at_s:.3f} s"

    def _arm_velocity(self, proximity: Proximity | None) -> np.ndarray | None:
        if self.mode is HandoverMode.NOMINAL:
            return None
        if self.mode is HandoverMode.PAUSED or proximity is None or proximity.away_direction is None:
            return _HOLD_ARM
        if proximity.separation_m >= self.cfg.clear_separation_m:
            return _HOLD_ARM
        return self.cfg.avoidance_speed_mps * proximity.away_direction

    def _why_not(self, proximity: Proximity | None) -> str:
        if self.mode is HandoverMode.NOMINAL:
            return ""
        waiting = f"{self.safe_streak}/{self.cfg.resume_after_safe} fresh safe"
        if self.mode is HandoverMode.PAUSED:
            return f"paused, {waiting}"
        if proximity is None or proximity.away_direction is None:
            return f"avoiding: no separation direction known, holding arm; {waiting}"
        if proximity.separation_m >= self.cfg.clear_separation_m:
            return f"avoiding: separation {proximity.separation_m:.3f} m clear, holding; {waiting}"
        gap = f"{proximity.separation_m:.3f} m"
        return f"avoiding: retreating from {proximity.surgeon_part}, separation {gap}; {waiting}"
