"""The scripted-expert interface: a seeded state machine of named phases that maps (observation,
privileged state) to an action of its environment's action space.

An expert is bound to one environment instance (it reads the environment's model for IK and the
full simulator state as privileged information, which a learned policy never sees). ``reset(seed)``
draws everything random about the episode's demonstration (timing, small offsets, noise) from
``seed`` alone, so ``env.reset(seed=s)`` + ``expert.reset(s)`` replays the same episode bit for bit.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any

import numpy as np


@dataclass(frozen=True)
class Phase:
    """One phase of a script: its name and how many control steps it lasts at most."""

    name: str
    max_steps: int


class ScriptedExpert(ABC):
    """Base class of the scripted experts.

    Attributes:
        phases: the phase names, in script order.
        phase: the current phase's name (``"done"`` after the last one).
        steps_in_phase: control steps spent in the current phase.
    """

    phases: tuple[str, ...] = ()

    def __init__(self) -> None:
        self.rng = np.random.default_rng(0)
        self.phase = self.phases[0] if self.phases else "done"
        self.steps_in_phase = 0

    def reset(self, seed: int | None = None) -> None:
        """Start a new demonstration; everything random in it comes from ``seed``."""
        # A stream of its own, so the expert's draws never shift the environment's.
        self.rng = np.random.default_rng([0x5EED, 0 if seed is None else int(seed)])
        self.phase = self.phases[0] if self.phases else "done"
        self.steps_in_phase = 0
        self._on_reset()

    @abstractmethod
    def _on_reset(self) -> None:
        """Subclass hook: draw the episode's randomisation from ``self.rng``."""

    def advance(self) -> None:
        """Move to the next phase."""
        i = self.phases.index(self.phase)
        self.phase = self.phases[i + 1] if i + 1 < len(self.phases) else "done"
        self.steps_in_phase = 0

    @property
    def done(self) -> bool:
        return self.phase == "done"

    @abstractmethod
    def act(self, obs: dict[str, Any], info: dict[str, Any]) -> np.ndarray:
        """The action for this control step, from the last observation and ``info`` (privileged)."""
