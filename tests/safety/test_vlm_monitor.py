"""VLM backend against a real OpenAI-protocol HTTP server on 127.0.0.1 (stdlib http.server in a thread)."""

from __future__ import annotations

import base64
import contextlib
import json
import threading
import time
import zlib
from collections.abc import Iterator
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

import numpy as np
import pytest

from roboassist_vla.safety import (
    BodyPart,
    Capsule,
    Frames,
    InteractionState,
    Label,
    PartKind,
    VLMMonitorConfig,
)
from roboassist_vla.safety.exceptions import InvalidConfigError, InvalidSignalError, MonitorBusyError
from roboassist_vla.safety.monitors import GeometricMonitor, VLMMonitor, parse_answer
from roboassist_vla.safety.monitors.cascade import CascadeMonitor
from roboassist_vla.safety.monitors.image_encoding import encode_png
from roboassist_vla.safety.monitors.vlm_prompt import ANSWER_SCHEMA, LABELS, SYSTEM_PROMPT

SLOW_S = 1.0

ANSWERS = {
    "safe": '{"label": "safe", "confidence": 0.93}',
    "risk": '```json\n{"label": "risk", "confidence": 0.8}\n```',
    "unsure": '{"label": "safe", "confidence": 0.2}',
    "malformed": "The handover looks fine to me.",
}


class _Handler(BaseHTTPRequestHandler):
    """Speaks POST /<mode>/v1/chat/completions; records the last request body for inspection."""

    def do_POST(self) -> None:
        body = json.loads(self.rfile.read(int(self.headers["Content-Length"])))
        self.server.requests.append((self.path, dict(self.headers), body))  # type: ignore[attr-defined]
        mode = self.path.split("/")[1]
        if not self.path.endswith("/v1/chat/completions"):
            return self._reply(404, {"error": "not found"})
        if mode == "error":
            return self._reply(500, {"error": {"message": "internal"}})
        if mode == "slow":
            time.sleep(SLOW_S)
            mode = "safe"
        if mode == "nochoices":
            return self._reply(200, {"object": "chat.completion", "choices": []})
        message = {"role": "assistant", "content": ANSWERS[mode]}
        self._reply(
            200,
            {
                "object": "chat.completion",
                "choices": [{"index": 0, "message": message, "finish_reason": "stop"}],
            },
        )

    def _reply(self, code: int, payload: dict) -> None:
        data = json.dumps(payload).encode()
        self.send_response(code)
        self.send_header("Content-Type", "application/json")
        self.send_header("Content-Length", str(len(data)))
        self.end_headers()
        with contextlib.suppress(BrokenPipeError, ConnectionResetError):  # the client gave up (timeout test)
            self.wfile.write(data)

    def log_message(self, *args: object) -> None:  # keep pytest output clean
        pass


@pytest.fixture(scope="module")
def server() -> Iterator[ThreadingHTTPServer]:
    httpd = ThreadingHTTPServer(("127.0.0.1", 0), _Handler)
    httpd.daemon_threads = True
    httpd.requests = []  # type: ignore[attr-defined]
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()
    yield httpd
    httpd.shutdown()
    httpd.server_close()


def _monitor(server: ThreadingHTTPServer, mode: str, timeout_s: float = 2.0) -> VLMMonitor:
    url = f"http://127.0.0.1:{server.server_address[1]}/{mode}/v1"
    return VLMMonitor(
        VLMMonitorConfig(base_url=url, model="test-vlm", timeout_s=timeout_s, api_key_env="RA_TEST_NO_KEY")
    )


def _frames(t: float = 12.5) -> Frames:
    rng = np.random.default_rng(0)
    return Frames(
        t, {"global": rng.integers(0, 255, (6, 8, 3), dtype=np.uint8), "wrist": np.zeros((4, 4, 3), np.uint8)}
    )


def test_safe_answer_and_protocol(server: ThreadingHTTPServer) -> None:
    a = _monitor(server, "safe").assess(_frames(), None)
    assert (a.label, a.confidence, a.observed_at_s, a.source) == (Label.SAFE, 0.93, 12.5, "vlm")
    assert 0.0 <= a.latency_s < 2.0
    path, headers, body = server.requests[-1]
    assert path == "/safe/v1/chat/completions" and "Authorization" not in headers
    assert body["model"] == "test-vlm" and body["messages"][0] == {"role": "system", "content": SYSTEM_PROMPT}
    schema = body["response_format"]["json_schema"]["schema"]
    assert body["response_format"]["type"] == "json_schema" and schema == ANSWER_SCHEMA
    assert schema["properties"]["label"]["enum"] == list(LABELS) == ["safe", "risk"]
    parts = body["messages"][1]["content"]
    assert parts[0]["type"] == "text" and "global, wrist" in parts[0]["text"]
    urls = [p["image_url"]["url"] for p in parts[1:]]
    assert len(urls) == 2 and all(u.startswith("data:image/png;base64,") for u in urls)
    png = base64.b64decode(urls[0].split(",", 1)[1])
    assert png == encode_png(_frames().images["global"])


def test_risk_answer_in_code_fence(server: ThreadingHTTPServer) -> None:
    a = _monitor(server, "risk").assess(_frames(), None)
    assert (a.label, a.confidence, a.reason) == (Label.RISK, 0.8, "model answer")


@pytest.mark.parametrize(
    ("mode", "reason"),
    [
        ("malformed", "malformed answer"),
        ("nochoices", "malformed answer"),
        ("error", "HTTP 500"),
        ("unsure", "low-confidence safe"),
    ],
)
def test_bad_answers_are_risk(server: ThreadingHTTPServer, mode: str, reason: str) -> None:
    a = _monitor(server, mode).assess(_frames(), None)
    assert a.label is Label.RISK and a.reason.startswith(reason)


def test_slow_answer_times_out_as_risk_and_late_answer_is_dropped(server: ThreadingHTTPServer) -> None:
    monitor = _monitor(server, "slow", timeout_s=0.2)
    start = time.monotonic()
    a = monitor.assess(_frames(), None)
    assert a.label is Label.RISK and a.reason.startswith("timeout")
    assert a.latency_s >= 0.2 and time.monotonic() - start < 0.2 + 0.5
    time.sleep(SLOW_S)  # the server answers "safe" now, after the deadline
    assert monitor.poll() is None  # ... and that late "safe" never surfaces


def test_unreachable_server_is_risk() -> None:
    monitor = VLMMonitor(
        VLMMonitorConfig(base_url="http://127.0.0.1:9/v1", timeout_s=1.0)
    )  # discard port: refused
    a = monitor.assess(_frames(), None)
    assert a.label is Label.RISK and a.reason.startswith("request failed")


def test_submit_poll_is_non_blocking(server: ThreadingHTTPServer) -> None:
    monitor = _monitor(server, "slow", timeout_s=3.0)
    start = time.monotonic()
    assert monitor.submit(_frames(1.0)) is True
    assert time.monotonic() - start < 0.2  # submit returns at once
    assert monitor.submit(_frames(2.0)) is False  # one request in flight
    assert monitor.poll() is None and monitor.busy
    with pytest.raises(MonitorBusyError):
        monitor.assess(_frames(3.0), None)
    deadline = time.monotonic() + 3.0
    result = None
    while result is None and time.monotonic() < deadline:
        result = monitor.poll()
        time.sleep(0.02)
    assert result is not None and result.label is Label.SAFE and result.observed_at_s == 1.0
    assert monitor.poll() is None  # delivered once


def test_poll_timeout_with_injected_clock(server: ThreadingHTTPServer) -> None:
    now = [100.0]
    url = f"http://127.0.0.1:{server.server_address[1]}/slow/v1"
    monitor = VLMMonitor(VLMMonitorConfig(base_url=url, timeout_s=0.5), clock=lambda: now[0])
    monitor.submit(_frames(7.0))
    assert monitor.poll() is None
    now[0] += 0.5
    a = monitor.poll()
    assert a is not None and a.label is Label.RISK and a.latency_s == 0.5 and a.observed_at_s == 7.0


def test_a_socket_that_gave_up_before_the_loop_looked_is_a_timeout(server: ThreadingHTTPServer) -> None:
    # The socket gives up 0.25 s in, after the 0.2 s deadline; the loop only looks at 0.6 s.
    url = f"http://127.0.0.1:{server.server_address[1]}/slow/v1"
    monitor = VLMMonitor(
        VLMMonitorConfig(base_url=url, timeout_s=0.2, api_key_env="RA_TEST_NO_KEY"), socket_timeout_s=0.25
    )
    monitor.submit(_frames(4.0))
    time.sleep(0.6)
    a = monitor.poll()
    assert a is not None and a.label is Label.RISK and a.reason == "timeout: no answer in 0.2 s"


def test_the_socket_must_outlast_the_deadline() -> None:
    cfg = VLMMonitorConfig(timeout_s=1.0, api_key_env="RA_TEST_NO_KEY")
    with pytest.raises(InvalidConfigError, match="socket_timeout_s"):
        VLMMonitor(cfg, socket_timeout_s=1.0)
    assert VLMMonitor(cfg).socket_timeout_s > cfg.timeout_s


# ---------------------------------------------------------------------------- simulated time
def _simulated(
    server, mode: str, now: list[float], latency_s: float, timeout_s: float = 0.5, **kw
) -> VLMMonitor:
    """A monitor on the injected clock ``now[0]`` whose answers take ``latency_s`` of it."""
    url = f"http://127.0.0.1:{server.server_address[1]}/{mode}/v1"
    cfg = VLMMonitorConfig(
        base_url=url, timeout_s=timeout_s, api_key_env="RA_TEST_NO_KEY", simulated_latency_s=latency_s
    )
    return VLMMonitor(cfg, clock=lambda: now[0], **kw)


def test_simulated_time_holds_an_early_answer_until_it_is_due(server: ThreadingHTTPServer) -> None:
    now = [10.0]
    monitor = _simulated(server, "safe", now, latency_s=0.1)
    assert monitor.submit(_frames(10.0))
    time.sleep(0.3)  # the HTTP answer is in long before the simulated clock reaches its due time
    now[0] = 10.05
    assert monitor.poll() is None and monitor.busy
    now[0] = 10.1
    a = monitor.poll()
    assert a is not None and (a.label, a.reason, a.observed_at_s) == (Label.SAFE, "model answer", 10.0)
    assert a.latency_s == pytest.approx(0.1)  # the modelled latency, not the physical one
    assert monitor.poll() is None and not monitor.busy


def test_simulated_time_waits_for_an_answer_that_is_due_but_not_in(server: ThreadingHTTPServer) -> None:
    now = [0.0]
    monitor = _simulated(server, "slow", now, latency_s=0.1, socket_timeout_s=5.0)
    monitor.submit(_frames(0.0))
    now[0] = 0.1  # due on the simulated clock at once; the server takes 1 s of wall clock
    a = monitor.poll()  # blocks for it
    assert a is not None and (a.label, a.reason) == (Label.SAFE, "model answer")
    assert a.latency_s == pytest.approx(0.1)


def test_simulated_wait_is_bounded_by_the_socket_and_is_a_timeout(server: ThreadingHTTPServer) -> None:
    now = [0.0]
    monitor = _simulated(server, "slow", now, latency_s=0.1, timeout_s=0.2, socket_timeout_s=0.3)
    monitor.submit(_frames(0.0))
    now[0] = 0.1
    start = time.monotonic()
    a = monitor.poll()
    assert a is not None and a.label is Label.RISK and a.reason.startswith("timeout")
    assert a.latency_s == pytest.approx(0.1) and time.monotonic() - start < SLOW_S
    time.sleep(SLOW_S)  # the server's late "safe" never surfaces
    assert monitor.poll() is None


def test_simulated_latency_past_the_timeout_holds_the_slot_until_it_ends(server: ThreadingHTTPServer) -> None:
    now = [0.0]
    monitor = _simulated(server, "safe", now, latency_s=0.8, timeout_s=0.5)
    monitor.submit(_frames(0.0))
    time.sleep(0.2)  # the HTTP answer is in; modelled, it is 0.8 s away all the same
    now[0] = 0.49
    assert monitor.poll() is None
    now[0] = 0.5
    a = monitor.poll()
    assert a is not None and a.label is Label.RISK and a.reason.startswith("timeout") and a.latency_s == 0.5
    now[0] = 0.7
    assert monitor.busy and not monitor.submit(_frames(0.7))  # the modelled request still runs
    now[0] = 0.8
    assert not monitor.busy and monitor.submit(_frames(0.8))


def test_a_simulated_time_monitor_is_polled_not_assessed() -> None:
    monitor = VLMMonitor(VLMMonitorConfig(api_key_env="RA_TEST_NO_KEY", simulated_latency_s=0.1))
    with pytest.raises(InvalidConfigError, match="simulated_latency_s"):
        monitor.assess(_frames(), None)


@pytest.mark.parametrize(
    "content",
    [
        '{"label": "SAFE "}',
        '{"label": "ok", "confidence": 0.9}',
        '{"label": "safe", "confidence": true}',
        "[1, 2]",
        42,
        '{"label": "safe", "confidence": 1.2}',
        '{"label": "safe", "confidence": 0.9, "note": "looks fine"}',  # not in the schema
    ],
)
def test_parse_answer_rejects(content: object) -> None:
    with pytest.raises(ValueError):
        parse_answer(content)


def test_inputs_and_png_roundtrip() -> None:
    with pytest.raises(InvalidSignalError, match="frames"):
        VLMMonitor().assess(None, None)
    with pytest.raises(InvalidSignalError, match="images"):
        Frames(0.0, {"global": np.zeros((4, 4), np.uint8)})
    image = np.random.default_rng(1).integers(0, 255, (5, 7, 3), dtype=np.uint8)
    png = encode_png(image)
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    idat = png[8 + 25 + 8 : -12]  # after signature + IHDR chunk, before IEND; skip length/type
    rows = np.frombuffer(zlib.decompress(idat), np.uint8).reshape(5, 1 + 7 * 3)
    assert np.all(rows[:, 0] == 0) and np.array_equal(rows[:, 1:].reshape(5, 7, 3), image)


# ------------------------------------------------------------------------------------------- cascade
def _state(t: float, hand_x: float, hand_v: float = 0.0) -> InteractionState:
    """A surgeon's non-receiving hand at ``hand_x`` (m) moving at ``hand_v`` (m/s, towards the robot
    hand at the origin when negative)."""
    a = np.array([hand_x, 0.0, 1.0])
    hand = BodyPart("other_hand", PartKind.SURGEON_HAND, Capsule(a, a, 0.04), np.array([hand_v, 0.0, 0.0]))
    z = np.array([0.0, 0.0, 1.0])
    robot = BodyPart(
        "robot_hand", PartKind.ROBOT_HAND, Capsule(z, z + np.array([0.1, 0.0, 0.0]), 0.05), np.zeros(3)
    )
    return InteractionState(t, (hand,), (robot,))


def _wait_for_answer(cascade: CascadeMonitor, frames: Frames, state: InteractionState, answers: int) -> None:
    deadline = time.monotonic() + 5.0
    while cascade.vlm_answers < answers and time.monotonic() < deadline:
        cascade.assess(frames, state)
        time.sleep(0.02)
    assert cascade.vlm_answers >= answers


def test_cascade_fast_risk_is_answered_at_once_while_the_vlm_is_still_thinking(server) -> None:
    cascade = CascadeMonitor(GeometricMonitor(), _monitor(server, "slow", timeout_s=3.0))
    start = time.monotonic()
    first = cascade.assess(_frames(1.0), _state(1.0, 0.4))  # far and still: safe, the VLM has not answered
    dart = cascade.assess(_frames(1.1), _state(1.1, 0.3, hand_v=-1.5))  # a hand darting in
    assert time.monotonic() - start < 0.5  # neither waited for the 1 s server
    assert first.label is Label.SAFE and "vlm: no answer yet" in first.reason
    assert dart.label is Label.RISK and dart.reason.startswith("geometric: risk (sudden hand motion")
    assert dart.observed_at_s == 1.1 and cascade.vlm.busy


def test_cascade_vlm_risk_vetoes_a_fast_safe_until_a_later_vlm_safe(server) -> None:
    cascade = CascadeMonitor(GeometricMonitor(), _monitor(server, "risk"))
    still = _state(2.0, 0.4)
    cascade.assess(_frames(2.0), still)
    _wait_for_answer(cascade, _frames(2.0), still, 1)
    vetoed = cascade.assess(_frames(2.5), _state(2.5, 0.4))
    assert vetoed.label is Label.RISK and "vlm: risk (model answer" in vetoed.reason
    assert vetoed.confidence == 0.8  # the VLM's
    cascade.vlm = _monitor(server, "safe")  # the scene is judged safe again
    _wait_for_answer(cascade, _frames(3.0), _state(3.0, 0.4), cascade.vlm_answers + 1)
    assert cascade.assess(_frames(3.5), _state(3.5, 0.4)).label is Label.SAFE


def test_cascade_vlm_timeout_is_a_risk_verdict(server) -> None:
    now = [0.0]
    url = f"http://127.0.0.1:{server.server_address[1]}/slow/v1"
    vlm = VLMMonitor(
        VLMMonitorConfig(base_url=url, timeout_s=0.5, api_key_env="RA_TEST_NO_KEY"), clock=lambda: now[0]
    )
    cascade = CascadeMonitor(GeometricMonitor(), vlm)
    assert cascade.assess(_frames(0.0), _state(0.0, 0.4)).label is Label.SAFE
    now[0] = 0.6
    late = cascade.assess(_frames(0.6), _state(0.6, 0.4))
    assert late.label is Label.RISK and "timeout" in late.reason


def test_cascade_validation() -> None:
    with pytest.raises(InvalidConfigError, match="vlm_period_s"):
        CascadeMonitor(GeometricMonitor(), VLMMonitor(VLMMonitorConfig(api_key_env="RA_TEST_NO_KEY")), -1.0)
    cascade = CascadeMonitor(GeometricMonitor(), VLMMonitor(VLMMonitorConfig(api_key_env="RA_TEST_NO_KEY")))
    with pytest.raises(InvalidSignalError, match="frames"):
        cascade.assess(None, _state(0.0, 0.4))
