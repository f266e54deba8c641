"""Camera frames of a running env for camera-based L2 backends, rendered at assessment time.

:class:`~roboassist_vla.runtime.supervised_control.SupervisedEnv` hands its monitor the privileged
state only (``assess(None, state)``). :class:`CameraMonitor` wraps a visual backend so that it can be
that monitor: on each call it renders the env's cameras from the same ``MjData`` the state was read
from, stamps them with the state's timestamp (the runtime's clock) and asks the wrapped backend.
Optionally it keeps every observation with the wrapped backend's answer and a ``reference``
backend's answer on the same state (the geometric ground truth): how the dataset is recorded and how
the learned monitor is scored in the loop.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import mujoco

from roboassist_vla.perception.interaction_classifier import DEFAULT_CAMERAS
from roboassist_vla.safety.exceptions import InvalidSignalError
from roboassist_vla.safety.interaction_monitor import (
    Assessment,
    Frames,
    InteractionMonitor,
    InteractionState,
)
from roboassist_vla.sim.rendering import CameraRenderer, RenderConfig


class CameraFrameSource:
    """Renders ``cameras`` of ``model`` at ``width`` × ``height`` pixels (one offscreen context)."""

    def __init__(
        self,
        model: mujoco.MjModel,
        cameras: Sequence[str] = DEFAULT_CAMERAS,
        width: int = 64,
        height: int = 64,
    ) -> None:
        self.cameras = tuple(cameras)
        self.renderer = CameraRenderer(model, RenderConfig(width, height))

    def capture(self, data: mujoco.MjData, timestamp_s: float) -> Frames:
        """Every camera's RGB image of ``data``, stamped ``timestamp_s`` (s)."""
        return Frames(timestamp_s, {c: self.renderer.rgb(data, c) for c in self.cameras})

    def close(self) -> None:
        self.renderer.close()


@dataclass(frozen=True, eq=False)
class Observation:
    """One call of :class:`CameraMonitor`: the frames, the backend's answer, the reference's answer."""

    frames: Frames
    assessment: Assessment
    reference: Assessment | None


class CameraMonitor(InteractionMonitor):
    """``inner`` judging frames rendered from ``data`` at each call (see the module docstring).

    ``reference`` (e.g. the geometric monitor) also judges each state, for the record only: its
    answer never reaches the regulator. ``record`` keeps every :class:`Observation` in ``history``.
    """

    def __init__(
        self,
        inner: InteractionMonitor,
        source: CameraFrameSource,
        data: mujoco.MjData,
        reference: InteractionMonitor | None = None,
        record: bool = False,
    ) -> None:
        self.inner, self.source, self.data, self.reference = inner, source, data, reference
        self.name = inner.name
        self.history: list[Observation] | None = [] if record else None

    def assess(self, frames: Frames | None, state: InteractionState | None) -> Assessment:
        if state is None:
            raise InvalidSignalError(
                "state", "CameraMonitor stamps its frames with the state's time; got None"
            )
        frames = self.source.capture(self.data, state.timestamp_s)
        assessment = self.inner.assess(frames, state)
        if self.history is not None:
            truth = None if self.reference is None else self.reference.assess(frames, state)
            self.history.append(Observation(frames, assessment, truth))
        return assessment
