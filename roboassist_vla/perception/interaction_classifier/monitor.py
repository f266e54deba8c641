"""Learned L2 backend: the project's tiny CNN on the global + wrist camera frames, behind the safety
layer's monitor interface (:class:`~roboassist_vla.safety.interaction_monitor.InteractionMonitor`).

Perception implements safety's interface, not the reverse: the safety core never imports this module
(nor torch); whoever builds monitors by name (the runtime's ``make_monitor``) imports it when asked for
``learned``.

Input: :class:`~roboassist_vla.safety.Frames` holding the cameras the weights were trained on (default
``global`` and ``right_wrist``, 64×64 RGB). The model judges the current frames together with the
previous call's (the change between them carries the velocity the geometric ground truth uses) and,
for weights trained with it, the robot's own arm velocity read from the state's robot parts (its
proprioception: no surgeon part of the state is used), so the monitor is stateful: the previous frames
are used when they are older than the current ones by at
most ``max_frame_gap_s``; otherwise (first call, a gap, time running backwards at a new episode) the
current frames stand in for them, as in training.

Answer: risk when p(risk) ≥ the threshold stored with the weights (chosen on validation seeds for a
target risk recall); confidence = the softmax probability of the answered label; latency = wall time
of encoding plus the forward pass (s); ``observed_at_s`` = the frames' timestamp.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import torch

from roboassist_vla.perception.interaction_classifier.config import DEFAULT_WEIGHTS
from roboassist_vla.perception.interaction_classifier.model import ego_motion, encode
from roboassist_vla.perception.interaction_classifier.training import load_weights
from roboassist_vla.safety.exceptions import InvalidSignalError
from roboassist_vla.safety.interaction_monitor import (
    Assessment,
    Frames,
    InteractionMonitor,
    InteractionState,
    Label,
)


class LearnedMonitor(InteractionMonitor):
    """CNN judge of camera frames; ``weights`` defaults to the committed file, ``threshold`` to its own."""

    name = "learned"

    def __init__(
        self,
        weights: Path | None = None,
        threshold: float | None = None,
        max_frame_gap_s: float = 0.1,
        threads: int | None = 1,
    ) -> None:
        """``threads``: torch's intra-op threads (a process-wide setting; None leaves it alone). The
        CNN takes ~1.5 ms on one thread and gains nothing from more, while on a loaded 2-core machine
        torch's default pool made a call 5-80x slower (p95 119 ms against 5.5 ms on one thread,
        measured in the demo's handover phase with two busy processes beside it)."""
        if threads is not None:
            if not (isinstance(threads, int) and threads >= 1):
                raise InvalidSignalError("LearnedMonitor.threads", f"{threads!r} is not an integer >= 1")
            torch.set_num_threads(threads)
        self.model, self.meta = load_weights(weights or DEFAULT_WEIGHTS)
        self.cameras: tuple[str, ...] = tuple(self.meta["cameras"])
        self.image_shape = (int(self.meta["height"]), int(self.meta["width"]), 3)
        self.threshold = float(self.meta["threshold"] if threshold is None else threshold)
        if not 0.0 < self.threshold < 1.0:
            raise InvalidSignalError("LearnedMonitor.threshold", f"{self.threshold!r} not in (0, 1)")
        self.max_frame_gap_s = max_frame_gap_s
        self.reset()

    def reset(self) -> None:
        """Forget the previous frames (the next call is a sequence's first)."""
        self._last: tuple[float, np.ndarray, np.ndarray] | None = None

    def _stack(self, frames: Frames) -> np.ndarray:
        images = []
        for camera in self.cameras:
            image = frames.images.get(camera)
            if image is None:
                raise InvalidSignalError("Frames.images", f"no {camera!r} image (needs {list(self.cameras)})")
            if image.shape != self.image_shape:
                raise InvalidSignalError(
                    f"Frames.images[{camera!r}]",
                    f"shape {image.shape}, the weights expect {self.image_shape}",
                )
            images.append(image)
        return np.stack(images)

    @property
    def uses_ego_motion(self) -> bool:
        """True when the weights take the robot's arm velocity (then ``assess`` needs the state)."""
        return bool(self.model.n_ego)

    def p_risk(
        self,
        current: np.ndarray,
        previous: np.ndarray,
        ego: np.ndarray | None = None,
        earlier: np.ndarray | None = None,
    ) -> float:
        """p(risk) of stacked (n_cameras, H, W, 3) uint8 current and previous frames and, for weights
        that use them, the (9,) ego motion (m/s, :func:`~roboassist_vla.perception.interaction_classifier.
        model.ego_motion`) and the frames one tick before ``previous`` (``earlier``; default ``previous``)."""
        if self.model.n_lags == 2 and earlier is None:
            earlier = previous
        earlier = earlier if self.model.n_lags == 2 else None
        x = torch.from_numpy(encode(current, previous, self.model.pool, earlier))[None]
        e = None if ego is None or not self.model.n_ego else torch.from_numpy(ego)[None]
        with torch.inference_mode():
            return float(torch.softmax(self.model(x, e), dim=1)[0, 1])

    def assess(self, frames: Frames | None, state: InteractionState | None) -> Assessment:
        if frames is None:
            raise InvalidSignalError("frames", "the learned backend judges camera frames; got None")
        start = time.perf_counter()
        ego = ego_motion(state) if self.model.n_ego else None  # raises on a missing state
        current = self._stack(frames)
        previous = earlier = current
        if self._last is not None and 0.0 < frames.timestamp_s - self._last[0] <= self.max_frame_gap_s:
            previous, earlier = self._last[1], self._last[2]  # the last call's frames and its predecessor
        self._last = (frames.timestamp_s, current, previous)
        p = self.p_risk(current, previous, ego, earlier)
        label = Label.RISK if p >= self.threshold else Label.SAFE
        confidence = p if label is Label.RISK else 1.0 - p
        reason = f"p(risk) = {p:.3f}, threshold {self.threshold:.2f}"
        return Assessment(
            label, confidence, time.perf_counter() - start, frames.timestamp_s, self.name, reason
        )
