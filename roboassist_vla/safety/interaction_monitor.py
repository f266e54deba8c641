"""L2 interaction monitor interface: ``assess(frames, state) -> Assessment``.

Every backend answers with the same :class:`Assessment`: a label (safe | risk), a confidence in
[0, 1], the latency from observation hand-in to answer (s, wall clock) and the timestamp of the
observation it judged (``observed_at_s``: the frames' timestamp for visual backends, the state
snapshot's timestamp for the geometric one; same clock as the runtime's ``now_s``). The handover
regulator uses ``observed_at_s`` to refuse stale assessments.

Inputs, world frame, SI units:

* :class:`Frames`: camera name → RGB image (H×W×3 uint8), with the time they were captured.
* :class:`InteractionState`: privileged capsules of surgeon parts and robot parts with their linear
  velocities (m/s), available in simulation (the ground truth) or from a body tracker.

Backends: :class:`~roboassist_vla.safety.monitors.geometric.GeometricMonitor` (ground truth) and
:class:`~roboassist_vla.safety.monitors.vlm.VLMMonitor` (OpenAI-compatible VLM endpoint). The learned
backend, :class:`~roboassist_vla.perception.interaction_classifier.monitor.LearnedMonitor` (a small
CNN on rendered global and wrist frames, trained on labels of the geometric monitor), implements the
same interface from perception: perception imports this package, never the reverse, so it stays pure.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass
from enum import Enum, StrEnum

import numpy as np

from roboassist_vla.safety.exceptions import InvalidSignalError
from roboassist_vla.safety.geometry import Capsule


class Label(StrEnum):
    SAFE = "safe"
    RISK = "risk"


@dataclass(frozen=True)
class Assessment:
    """One judgement of one observation; ``reason`` says why (model answer, timeout, error …)."""

    label: Label
    confidence: float
    latency_s: float
    observed_at_s: float
    source: str
    reason: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.label, Label):
            raise InvalidSignalError("Assessment.label", f"expected Label, got {self.label!r}")
        if not 0.0 <= self.confidence <= 1.0:
            raise InvalidSignalError("Assessment.confidence", f"{self.confidence!r} not in [0, 1]")
        if not self.latency_s >= 0.0:
            raise InvalidSignalError("Assessment.latency_s", f"{self.latency_s!r} is not >= 0")
        if not math.isfinite(self.observed_at_s):
            raise InvalidSignalError("Assessment.observed_at_s", f"{self.observed_at_s!r} is not finite")

    @property
    def is_safe(self) -> bool:
        return self.label is Label.SAFE


@dataclass(frozen=True, eq=False)
class Frames:
    """Camera images captured at ``timestamp_s`` (s): name → H×W×3 uint8 RGB."""

    timestamp_s: float
    images: Mapping[str, np.ndarray]

    def __post_init__(self) -> None:
        if not math.isfinite(self.timestamp_s):
            raise InvalidSignalError("Frames.timestamp_s", f"{self.timestamp_s!r} is not finite")
        if not self.images:
            raise InvalidSignalError("Frames.images", "no camera image")
        for name, image in self.images.items():
            if not (
                isinstance(image, np.ndarray)
                and image.dtype == np.uint8
                and image.ndim == 3
                and image.shape[2] == 3
            ):
                got = getattr(image, "shape", type(image).__name__), getattr(image, "dtype", None)
                raise InvalidSignalError(f"Frames.images[{name!r}]", f"expected H×W×3 uint8, got {got}")


class PartKind(Enum):
    """What a body part is to L2.

    ``SURGEON_RECEIVING``: the receiving hand and forearm, the handover's target (the robot hand may
    touch it). ``SURGEON_HAND``: any other surgeon hand (protected like the body, but its fast motion
    is a "sudden hand motion"). ``SURGEON_BODY``: everything else of the surgeon.
    """

    SURGEON_BODY = "surgeon_body"
    SURGEON_HAND = "surgeon_hand"
    SURGEON_RECEIVING = "surgeon_receiving"
    ROBOT_ARM = "robot_arm"
    ROBOT_HAND = "robot_hand"


_SURGEON_KINDS = (PartKind.SURGEON_BODY, PartKind.SURGEON_HAND, PartKind.SURGEON_RECEIVING)
_ROBOT_KINDS = (PartKind.ROBOT_ARM, PartKind.ROBOT_HAND)


@dataclass(frozen=True, eq=False)
class BodyPart:
    """A body link as a 3-D capsule (world frame, m) with its linear velocity (world frame, m/s)."""

    name: str
    kind: PartKind
    capsule: Capsule
    velocity: np.ndarray

    def __post_init__(self) -> None:
        if self.capsule.dim != 3:
            raise InvalidSignalError(
                f"BodyPart[{self.name!r}].capsule", f"expected a 3-D capsule, got {self.capsule.dim}-D"
            )
        velocity = np.array(self.velocity, dtype=float)
        if velocity.shape != (3,) or not np.all(np.isfinite(velocity)):
            raise InvalidSignalError(
                f"BodyPart[{self.name!r}].velocity", f"expected a finite 3-vector, got {self.velocity!r}"
            )
        velocity.flags.writeable = False
        object.__setattr__(self, "velocity", velocity)


@dataclass(frozen=True, eq=False)
class InteractionState:
    """Privileged snapshot at ``timestamp_s`` (s) of the surgeon's and the robot's body parts."""

    timestamp_s: float
    surgeon: tuple[BodyPart, ...]
    robot: tuple[BodyPart, ...]

    def __post_init__(self) -> None:
        if not math.isfinite(self.timestamp_s):
            raise InvalidSignalError("InteractionState.timestamp_s", f"{self.timestamp_s!r} is not finite")
        for side, parts, kinds in (
            ("surgeon", self.surgeon, _SURGEON_KINDS),
            ("robot", self.robot, _ROBOT_KINDS),
        ):
            if not parts:
                raise InvalidSignalError(f"InteractionState.{side}", "no body part")
            for part in parts:
                if part.kind not in kinds:
                    raise InvalidSignalError(
                        f"InteractionState.{side}[{part.name!r}]",
                        f"kind {part.kind.value} on the {side} side",
                    )
        object.__setattr__(self, "surgeon", tuple(self.surgeon))
        object.__setattr__(self, "robot", tuple(self.robot))


class InteractionMonitor(ABC):
    """A backend of L2. ``assess`` returns an answer for the given observation, never ``None``.

    A backend that needs an input it was not given (frames for a visual backend, state for the
    geometric one) raises :class:`InvalidSignalError`: a wiring error must not look like a judgement.
    """

    name: str = "monitor"

    @abstractmethod
    def assess(self, frames: Frames | None, state: InteractionState | None) -> Assessment:
        """Judge one observation."""
