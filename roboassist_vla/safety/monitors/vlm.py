"""VLM L2 backend: any OpenAI-compatible vision chat-completions endpoint, asynchronous, with timeout.

Protocol: ``POST {base_url}/chat/completions`` with a system prompt, and one user message holding
a text part and one ``image_url`` part per camera (PNG data URL), asking for a reply under a JSON
schema; the exact request, the label set and the local servers it works with (vLLM, llama.cpp
server, Ollama) are in :mod:`.vlm_prompt`. The model must answer with the JSON object
``{"label": "safe" | "risk", "confidence": <number in [0, 1]>}`` (a Markdown code fence around it
is tolerated; any other field makes it malformed).

Fail-safe rules — the backend never produces "safe" unless the model said so clearly:

* no answer within ``timeout_s`` of submission ⇒ risk (reason "timeout"); a late answer is dropped,
  and so is a socket that gave up (also "timeout": the socket's bound is longer than the deadline);
* HTTP error, connection error, malformed JSON, missing or unknown fields ⇒ risk, with the reason;
* "safe" with confidence below ``min_safe_confidence`` ⇒ risk.

Concurrency: one request in flight at a time, run in a daemon thread. :meth:`VLMMonitor.submit` is
non-blocking (returns False while busy); :meth:`VLMMonitor.poll` returns the finished assessment
once, or the timeout risk once the deadline has passed. :meth:`VLMMonitor.assess` is the blocking
form of the common interface (submit, then wait at most ``timeout_s``).

When an answer is handed to the loop follows :class:`~.answer_schedule.AnswerSchedule`: in real time
(the default, the robot) when it arrives; in simulated time (``VLMMonitorConfig.simulated_latency_s``
= L, a test double on the simulator's clock) at the first poll L after submission — the poll then
blocks until the HTTP answer is physically in, for at most ``socket_timeout_s`` wall seconds since
submission (longer: a timeout risk) — so an answer costs the loop the ticks of L whatever the load.
"""

from __future__ import annotations

import json
import os
import threading
import time
import urllib.error
import urllib.request
from collections.abc import Callable
from dataclasses import dataclass, field, replace

from roboassist_vla.safety.config import VLMMonitorConfig
from roboassist_vla.safety.exceptions import InvalidConfigError, InvalidSignalError, MonitorBusyError
from roboassist_vla.safety.interaction_monitor import (
    Assessment,
    Frames,
    InteractionMonitor,
    InteractionState,
    Label,
)
from roboassist_vla.safety.monitors.answer_schedule import AnswerSchedule, Release
from roboassist_vla.safety.monitors.image_encoding import png_data_url
from roboassist_vla.safety.monitors.vlm_prompt import parse_answer, request_body


@dataclass
class _Request:
    observed_at_s: float
    submitted_at: float  # s, the monitor's clock
    submitted_wall: float  # s, time.monotonic(): the wall-clock bound of a simulated-time wait
    done: threading.Event = field(default_factory=threading.Event)
    result: Assessment | None = None  # set before ``done``


def _socket_timed_out(exc: OSError) -> bool:
    # urllib raises TimeoutError from a read and wraps one in URLError from the connect.
    return isinstance(exc, TimeoutError) or isinstance(getattr(exc, "reason", None), TimeoutError)


class VLMMonitor(InteractionMonitor):
    """Asynchronous VLM judge; ``clock`` (s, monotonic) times latency and the timeout.

    ``cfg.simulated_latency_s`` (s; None, the default: real time) is the answer time modelled in
    simulated time (module docstring); pass the simulator's ``clock`` with it. ``socket_timeout_s``
    bounds each HTTP request in wall-clock seconds, strictly longer than ``timeout_s`` (default
    2·``timeout_s``): the monitor's deadline, not the socket, decides a timeout. With a simulated
    ``clock`` (a sim loop that may run slower than real time) raise it; a timed-out request is a
    risk either way.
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
        self.schedule = AnswerSchedule(self.cfg.timeout_s, self.cfg.simulated_latency_s)
        self.socket_timeout_s = 2.0 * self.cfg.timeout_s if socket_timeout_s is None else socket_timeout_s
        if not self.socket_timeout_s > self.cfg.timeout_s:
            raise InvalidConfigError(
                "VLMMonitor",
                "socket_timeout_s",
                self.socket_timeout_s,
                f"> timeout_s = {self.cfg.timeout_s} s",
            )
        self._api_key = os.environ.get(self.cfg.api_key_env, "")
        self._lock = threading.Lock()
        self._inflight: _Request | None = None  # its answer is still owed to the loop
        self._abandoned: _Request | None = None  # timed out; may still hold the request slot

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
            if _socket_timed_out(exc):
                return self._risk(
                    req, f"timeout: the socket gave up after {self.socket_timeout_s} s", self._elapsed(req)
                )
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

    def _wall_left(self, req: _Request) -> float:
        return max(0.0, self.socket_timeout_s - (time.monotonic() - req.submitted_wall))

    def _timeout(self, req: _Request, waited_s: float) -> Assessment:
        return self._risk(req, f"timeout: no answer in {self.cfg.timeout_s} s", waited_s)

    def _busy_locked(self) -> bool:
        if self._inflight is not None:
            return True
        old = self._abandoned
        if old is None:
            return False
        if not self.schedule.slot_free(self._elapsed(old), old.done.is_set()):
            return True
        # At most one worker thread: in simulated time the modelled request has ended, so wait for
        # its worker (its answer is dropped) rather than let the next submission depend on the load.
        if not old.done.wait(self._wall_left(old)):
            return True
        self._abandoned = None
        return False

    @property
    def busy(self) -> bool:
        """True while a request is in flight, or an abandoned (timed-out) one still holds the slot."""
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
            req = _Request(frames.timestamp_s, self._clock(), time.monotonic())
            self._inflight = req
            worker = threading.Thread(target=self._run, args=(req, snapshot), name="vlm-monitor", daemon=True)
            worker.start()
        return req

    def submit(self, frames: Frames) -> bool:
        """Start judging ``frames`` in the background; False (nothing started) while busy."""
        return self._start(frames) is not None

    def poll(self) -> Assessment | None:
        """The finished assessment (once), the timeout risk (once), or None while still waiting; in
        simulated time it blocks for an answer that is due but not in yet (module docstring)."""
        with self._lock:
            req = self._inflight
            if req is None:
                return None
            waited = self._elapsed(req)
            answered = req.result.latency_s if req.done.is_set() and req.result is not None else None
            release = self.schedule.release(waited, answered)
            if release is Release.WAIT:
                return None
            self._inflight = None
            if release is Release.TIMEOUT:
                self._abandoned = req  # the worker's late result is never read
                return self._timeout(req, waited)
        if not req.done.wait(self._wall_left(req)):  # only in simulated time can it be not in yet
            with self._lock:
                self._abandoned = req
            return self._risk(req, f"timeout: no answer in {self.socket_timeout_s} s of wall clock", waited)
        assert req.result is not None, "the worker sets its result before done"
        # In simulated time the answer took the modelled latency, whenever it physically arrived.
        return replace(req.result, latency_s=waited) if self.schedule.simulated else req.result

    # -- common interface ------------------------------------------------------------------------

    def assess(self, frames: Frames | None, state: InteractionState | None) -> Assessment:
        """Blocking: submit ``frames`` and wait at most ``timeout_s`` for the answer (real time only:
        a simulated clock does not advance while the loop blocks, so that monitor is polled)."""
        if self.schedule.simulated:
            raise InvalidConfigError(
                "VLMMonitorConfig",
                "simulated_latency_s",
                self.schedule.latency_s,
                "None for the blocking assess()",
            )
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
                self._inflight, self._abandoned = None, req
            result = self._timeout(req, self._elapsed(req))
        return result
