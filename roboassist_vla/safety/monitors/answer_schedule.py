"""When an asynchronous L2 answer reaches the control loop, and when its request slot frees.

Times are seconds since the request was submitted, on the monitor's clock (the wall clock on the
robot, the simulator's clock in simulation). Two modes:

* real time (``latency_s`` None, the robot): an answer reaches the loop when it has arrived, if it
  arrived before ``timeout_s``; an answer that arrived at or after ``timeout_s`` (a socket that gave
  up late included), or none by then, is the timeout. An abandoned request keeps the one request
  slot until its answer has physically arrived.
* simulated time (``latency_s`` = L, the simulator): the answer is modelled to take L. It reaches the
  loop once L has passed (the loop then waits for the physical HTTP answer if it is not in yet), or,
  when L >= ``timeout_s``, the timeout comes at ``timeout_s``; an abandoned request keeps the slot
  until L has passed. When the physical answer arrived plays no part, so the ticks an answer costs do
  not depend on how fast the machine steps the simulation.

A time counts as reached within :data:`CLOCK_TOLERANCE_S`: a simulated clock summed tick by tick can
fall an ulp short of a due time that is a whole number of ticks.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

from roboassist_vla.safety.exceptions import InvalidConfigError

CLOCK_TOLERANCE_S = 1e-9


def _reached(elapsed_s: float, due_s: float) -> bool:
    return elapsed_s >= due_s - CLOCK_TOLERANCE_S


class Release(Enum):
    """What the loop gets from a request in flight now."""

    WAIT = "wait"  # nothing yet
    ANSWER = "answer"  # the answer (in simulated time, once it has physically arrived)
    TIMEOUT = "timeout"  # the timeout risk; the answer, whenever it comes, is dropped


@dataclass(frozen=True)
class AnswerSchedule:
    """The release rule of the module docstring: ``timeout_s`` (s, > 0) and ``latency_s`` (s, >= 0,
    or None for real time)."""

    timeout_s: float
    latency_s: float | None = None

    def __post_init__(self) -> None:
        if not (isinstance(self.timeout_s, (int, float)) and 0.0 < self.timeout_s < math.inf):
            raise InvalidConfigError("AnswerSchedule", "timeout_s", self.timeout_s, "> 0 s and finite")
        if self.latency_s is not None and not (
            isinstance(self.latency_s, (int, float)) and 0.0 <= self.latency_s < math.inf
        ):
            raise InvalidConfigError(
                "AnswerSchedule", "latency_s", self.latency_s, "None or >= 0 s and finite"
            )

    @property
    def simulated(self) -> bool:
        return self.latency_s is not None

    def release(self, waited_s: float, answered_after_s: float | None) -> Release:
        """The release ``waited_s`` after submission; ``answered_after_s``: when the physical answer
        arrived (None: not yet), read in real time only."""
        if self.latency_s is None:
            if answered_after_s is not None:
                return Release.TIMEOUT if _reached(answered_after_s, self.timeout_s) else Release.ANSWER
            return Release.TIMEOUT if _reached(waited_s, self.timeout_s) else Release.WAIT
        if not _reached(self.latency_s, self.timeout_s):
            return Release.ANSWER if _reached(waited_s, self.latency_s) else Release.WAIT
        return Release.TIMEOUT if _reached(waited_s, self.timeout_s) else Release.WAIT

    def slot_free(self, waited_s: float, answered: bool) -> bool:
        """Whether a timed-out request ``waited_s`` after submission no longer holds the request slot
        (``answered``: its physical answer arrived). In simulated time the caller still waits for the
        physical answer before it starts the next request: one request in flight at a time."""
        if self.latency_s is None:
            return answered
        return _reached(waited_s, self.latency_s)
