"""A local OpenAI-compatible VLM endpoint with known accuracy and latency: the oracle VLM.

No vision-language model runs on this machine, so the VLM L2 backend
(:class:`~roboassist_vla.safety.monitors.VLMMonitor`) is exercised in the sim loop against this
stand-in for the *remote* model only: a real HTTP server (stdlib ``http.server``, threaded, on
127.0.0.1) speaking ``POST /v1/chat/completions``. It answers each request with the label that was
registered for exactly the images in it (the ground truth of the state they were rendered from: the
geometric monitor's label, via :meth:`OracleVLMServer.labelling`), ``delay_s`` wall-clock seconds
after the request arrived (0 by default: at once) — a perfect judge, whose only imperfection in the
loop is the latency the client models (below). Images it was never told about are answered "risk" (a
VLM that cannot tell must not say "safe").

The remote model's latency L is a simulated quantity: the client models it,
``VLMMonitor(VLMMonitorConfig(..., simulated_latency_s=L), clock=lambda: env.time)``, so each
answer reaches the loop at the first tick L after its frames, the loop waiting for the HTTP reply if
it is not in yet; an answer then costs the ticks of L however fast or slow this machine steps the
simulation. ``delay_s`` only makes the physical reply slow (the tests of that wait). The server runs
on the wall clock on purpose: on the simulator's clock, the loop would wait at the due tick for a
reply that waits for the simulation to advance.

Every request is kept in :attr:`OracleVLMServer.requests` (arrival wall time, label, known or not).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import threading
import time
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

from roboassist_vla.safety.interaction_monitor import (
    Assessment,
    Frames,
    InteractionMonitor,
    InteractionState,
    Label,
)
from roboassist_vla.safety.monitors.image_encoding import png_data_url


def images_key(urls: Iterable[str]) -> str:
    """The registry key of one request's images: a digest of their data URLs, in order."""
    digest = hashlib.sha256()
    for url in urls:
        digest.update(url.encode("ascii"))
        digest.update(b"\0")
    return digest.hexdigest()


@dataclass(frozen=True)
class OracleRequest:
    """One request the server answered: when it arrived (s, ``time.monotonic``), what it answered."""

    arrived_s: float
    label: Label
    known: bool


class _Handler(BaseHTTPRequestHandler):
    server: _OracleHTTPServer

    def do_POST(self) -> None:
        oracle = self.server.oracle
        arrived = time.monotonic()
        if self.path.rstrip("/") != "/v1/chat/completions":
            return self._reply(404, {"error": {"message": f"no route {self.path}"}})
        try:
            body = json.loads(self.rfile.read(int(self.headers["Content-Length"])))
            parts = body["messages"][-1]["content"]
            urls = [p["image_url"]["url"] for p in parts if p.get("type") == "image_url"]
        except (KeyError, IndexError, TypeError, ValueError) as exc:
            return self._reply(400, {"error": {"message": f"bad request: {exc}"}})
        label = oracle.lookup(urls)
        oracle.record(OracleRequest(arrived, label or Label.RISK, label is not None))
        oracle.wait(oracle.delay_s)
        answer = {"label": (label or Label.RISK).value, "confidence": 0.95 if label else 0.5}
        message = {"role": "assistant", "content": json.dumps(answer)}
        self._reply(
            200,
            {
                "id": f"oracle-{len(oracle.requests)}",
                "object": "chat.completion",
                "model": body.get("model", "oracle"),
                "choices": [{"index": 0, "message": message, "finish_reason": "stop"}],
                "usage": {"prompt_tokens": 0, "completion_tokens": 0, "total_tokens": 0},
            },
        )

    def _reply(self, code: int, payload: Mapping[str, object]) -> None:
        data = json.dumps(payload).encode()
        self.send_response(code)
        self.send_header("Content-Type", "application/json")
        self.send_header("Content-Length", str(len(data)))
        self.end_headers()
        with contextlib.suppress(BrokenPipeError, ConnectionResetError):  # the client timed out and left
            self.wfile.write(data)

    def log_message(self, *args: object) -> None:  # no per-request lines on stderr
        pass


class _OracleHTTPServer(ThreadingHTTPServer):
    daemon_threads = True
    oracle: OracleVLMServer


class OracleVLMServer:
    """The oracle endpoint (module docstring); a context manager that serves in a daemon thread."""

    def __init__(self, delay_s: float = 0.0) -> None:
        self.delay_s = delay_s  # s, wall clock; may be changed while serving, read per request
        self._closed = threading.Event()
        self._labels: dict[str, Label] = {}
        self._lock = threading.Lock()
        self.requests: list[OracleRequest] = []
        self._httpd = _OracleHTTPServer(("127.0.0.1", 0), _Handler)
        self._httpd.oracle = self
        self._thread = threading.Thread(target=self._httpd.serve_forever, name="oracle-vlm", daemon=True)
        self._thread.start()

    @property
    def base_url(self) -> str:
        """The OpenAI ``base_url`` of this server (``VLMMonitorConfig.base_url``)."""
        return f"http://127.0.0.1:{self._httpd.server_address[1]}/v1"

    def register(self, frames: Frames, label: Label) -> None:
        """The true label of ``frames`` (the images in the order the VLM backend sends them)."""
        key = images_key(png_data_url(image) for image in frames.images.values())
        with self._lock:
            self._labels[key] = label

    def lookup(self, urls: Iterable[str]) -> Label | None:
        with self._lock:
            return self._labels.get(images_key(urls))

    def wait(self, seconds: float) -> None:
        """Block the calling handler ``seconds`` of wall clock (less if the server closes)."""
        self._closed.wait(seconds)

    def record(self, request: OracleRequest) -> None:
        with self._lock:
            self.requests.append(request)

    def labelling(self, truth: InteractionMonitor) -> InteractionMonitor:
        """A reference monitor for :class:`~.supervised_control.SupervisedEnv`: ``truth`` judges each
        L2 tick's state and its label is registered for that tick's frames before they are submitted."""
        return _Labelling(self, truth)

    def close(self) -> None:
        self._closed.set()  # handlers still delaying answer now
        self._httpd.shutdown()
        self._httpd.server_close()

    def __enter__(self) -> OracleVLMServer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class _Labelling(InteractionMonitor):
    def __init__(self, server: OracleVLMServer, truth: InteractionMonitor) -> None:
        self.server, self.truth, self.name = server, truth, truth.name

    def assess(self, frames: Frames | None, state: InteractionState | None) -> Assessment:
        answer = self.truth.assess(frames, state)
        if frames is not None:
            self.server.register(frames, answer.label)
        return answer
