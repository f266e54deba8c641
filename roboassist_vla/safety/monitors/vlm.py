"""VLM L2 backend: any OpenAI-compatible vision chat-completions endpoint, asynchronous, with timeout.

Protocol: ``POST {base_url}/chat/completions`` with a system prompt, and one user message holding
a text part and one ``image_url`` part per camera (PNG data URL), asking for a reply under a JSON
schema; the exact request, the label set and the local servers it works with (vLLM, llama.cpp
server, Ollama) are in :mod:`.vlm_prompt`. The model must answer with the JSON object
``{"label": "safe" | "risk", "confidence": <number in [0, 1]>}`` (a Markdown code fence around it
is tolerated; any other field makes it malformed).

Fail-safe rules — the backend never produces "safe" unless the model said so clearly:

* no answer within ``timeout_s`` of submission ⇒ risk (reason "timeout"); a late answer is dropped;
* HTTP error, connection error, malformed JSON, missing or unknown fields ⇒ risk, with the reason;
* "safe" with confidence below ``min_safe_confidence`` ⇒ risk.

Concurrency: one request in flight at a time, run in a daemon thread. :meth:`VLMMonitor.submit` is
non-blocking (returns False while busy); :meth:`VLMMonitor.poll` returns the finished assessment
once, or the timeout risk once the deadline has passed. :meth:`VLMMonitor.assess` is the blocking
form of the common interface (submit, then wait at most ``timeout_s``).
"""

from __future__ import annotations

import json
import os
import threading
import time
import urllib.error
import urllib.request
from collections.abc import Callable
from dataclasses import dataclass, field

from roboassist_vla.safety.config import VLMMonitorConfig
from roboassist_vla.safety.exceptions import InvalidConfigError, InvalidSignalError, MonitorBusyError
from roboassist_vla.safety.interaction_monitor import (
    Assessment,
    Frames,
    InteractionMonitor,
    InteractionState,
    Label,
)
from roboassist_vla.safety.monitors.image_encoding import png_data_url
from roboassist_vla.safety.monitors.vlm_prompt import parse_answer, request_body


@dataclass
class _Request:
    observed_at_s: float
    submitted_at: float
    done: threading.Event = field(default_factory=threading.Event)
    result: Assessment | None = None


class VLMMonitor(InteractionMonitor):
    """Asynchronous VLM judge; ``clock`` (s, monotonic) times latency and the timeout.

    ``socket_timeout_s`` bounds each HTTP request in wall-clock seconds (default ``timeout_s``). With
    a simulated ``clock`` (the sim loop's, which may run slower than real time) raise it, so that
    the socket does not give up before the simulated timeout is due; a timed-out request is a risk
    either way.
    """

    name = "vlm"

    def __init__(
        self,
        cfg: VLMMonitorConfig | None = None,
        clock: Callable[[], float] = time.monotonic,
        socket_timeout_s: float | None = None,
    ) -> None:
        self.cfg = cfg or VLMMonitorConfig()
        self._clock = clock
        self.socket_timeout_s = self.cfg.timeout_s if socket_timeout_s is None else socket_timeout_s
        if not self.socket_timeout_s > 0.0:
            raise InvalidConfigError("VLMMonitor", "socket_timeout_s", self.socket_timeout_s, "> 0 s")
        self._api_key = os.environ.get(self.cfg.api_key_env, "")
        self._lock = threading.Lock()
        self._inflight: _Request | None = None
        self._worker: threading.Thread | None = None

    # -- request ---------------------------------------------------------------------------------

    def _payload(self, frames: Frames) -> bytes:
        urls = [png_data_url(image) for image in frames.images.values()]
        body = request_body(self.cfg.model, list(frames.images), urls, self.cfg.max_tokens)
        return json.dumps(body).encode("utf-8")

    def _elapsed(self, req: _Request) -> float:
        # Never negative: a simulated clock restarts at an episode reset while a request is in flight.
        return max(0.0, self._clock() - req.submitted_at)

    def _risk(self, req: _Request, reason: str, latency_s: float) -> Assessment:
        return Assessment(Label.RISK, 0.0, latency_s, req.observed_at_s, self.name, reason)

    def _judge(self, req: _Request, payload: bytes) -> Assessment:
        headers = {"Content-Type": "application/json"}
        if self._api_key:
            headers["Authorization"] = f"Bearer {self._api_key}"
        url = self.cfg.base_url.rstrip("/") + "/chat/completions"
        http = urllib.request.Request(url, data=payload, headers=headers, method="POST")
        try:
            with urllib.request.urlopen(http, timeout=self.socket_timeout_s) as response:
                body = json.loads(response.read().decode("utf-8"))
            content = body["choices"][0]["message"]["content"]
            label, confidence = parse_answer(content)
        except urllib.error.HTTPError as exc:
            return self._risk(req, f"HTTP {exc.code}", self._elapsed(req))
        except (KeyError, IndexError, TypeError, ValueError) as exc:
            return self._risk(req, f"malformed answer: {exc}", self._elapsed(req))
        except OSError as exc:  # connection refused, socket timeout, URLError
            return self._risk(req, f"request failed: {exc}", self._elapsed(req))
        latency = self._elapsed(req)
        if label is Label.SAFE and confidence < self.cfg.min_safe_confidence:
            return Assessment(
                Label.RISK, confidence, latency, req.observed_at_s, self.name, "low-confidence safe"
            )
        return Assessment(label, confidence, latency, req.observed_at_s, self.name, "model answer")

    def _run(self, req: _Request, frames: Frames) -> None:
        try:
            # PNG encoding runs here, in the worker, so submit() costs the control loop only a copy.
            result = self._judge(req, self._payload(frames))
        except Exception as exc:  # any failure must become an explicit risk, never a silent safe
            result = self._risk(req, f"backend error: {type(exc).__name__}: {exc}", self._elapsed(req))
        req.result = result
        req.done.set()

    # -- asynchronous interface ------------------------------------------------------------------

    def _busy_locked(self) -> bool:
        # At most one worker thread: an abandoned request still blocks until its socket times out.
        return self._inflight is not None or (self._worker is not None and self._worker.is_alive())

    @property
    def busy(self) -> bool:
        """True while a request is in flight, or an abandoned (timed-out) one has not finished yet."""
        with self._lock:
            return self._busy_locked()

    def _start(self, frames: Frames) -> _Request | None:
        if not isinstance(frames, Frames):
            raise InvalidSignalError("frames", f"expected Frames, got {type(frames).__name__}")
        with self._lock:
            if self._busy_locked():
                return None
            # The renderer may reuse its buffers: the worker judges the frames as they were now.
            snapshot = Frames(frames.timestamp_s, {k: v.copy() for k, v in frames.images.items()})
            req = _Request(frames.timestamp_s, self._clock())
            self._inflight = req
            self._worker = threading.Thread(
                target=self._run, args=(req, snapshot), name="vlm-monitor", daemon=True
            )
            self._worker.start()
        return req

    def submit(self, frames: Frames) -> bool:
        """Start judging ``frames`` in the background; False (nothing started) while busy."""
        return self._start(frames) is not None

    def poll(self) -> Assessment | None:
        """The finished assessment (once), the timeout risk (once), or None while still waiting."""
        with self._lock:
            req = self._inflight
            if req is None:
                return None
            if req.done.is_set():
                self._inflight = None
                return req.result
            waited = self._elapsed(req)
            if waited >= self.cfg.timeout_s:
                self._inflight = None  # the worker's late result is never read
                return self._risk(req, f"timeout: no answer in {self.cfg.timeout_s} s", waited)
            return None

    # -- common interface ------------------------------------------------------------------------

    def assess(self, frames: Frames | None, state: InteractionState | None) -> Assessment:
        """Blocking: submit ``frames`` and wait at most ``timeout_s`` for the answer."""
        if frames is None:
            raise InvalidSignalError("frames", "the VLM backend judges camera frames; got None")
        req = self._start(frames)
        if req is None:
            raise MonitorBusyError(self.name)
        req.done.wait(self.cfg.timeout_s)
        result = self.poll()
        if result is None:
            # Event wait and clock may disagree by µs at the deadline: the answer is late, a timeout.
            with self._lock:
                self._inflight = None
            result = self._risk(req, f"timeout: no answer in {self.cfg.timeout_s} s", self._elapsed(req))
        return result
