"""The VLM L2 backend in the sim loop: ``SupervisedEnv`` + ``VLMMonitor`` against a real local HTTP server.

The server (``runtime.vlm_oracle``: stdlib threaded ``http.server`` speaking OpenAI chat-completions)
stands in for the remote VLM only: it answers the geometric ground truth of exactly the frames it is
sent. The VLM's latency and timeout count simulated seconds (the env clock): the monitor's
simulated-time mode hands an answer to the loop at the first tick ``delay`` after its frames, waiting
for the HTTP reply if it is not in yet, so the ticks an answer costs do not depend on how loaded this
machine is. Between submission and answer the loop keeps ticking (the lags below).
"""

import math

import pytest

from roboassist_vla.perception.interaction_classifier.frames import CameraFrameSource
from roboassist_vla.runtime import safety_scenarios as sc
from roboassist_vla.runtime.supervised_control import SupervisedEnv
from roboassist_vla.runtime.vlm_oracle import OracleVLMServer
from roboassist_vla.safety import HandoverMode, Label, Layer, SafetyConfig, VLMMonitorConfig
from roboassist_vla.safety.config import HandoverConfig
from roboassist_vla.safety.monitors import GeometricMonitor, VLMMonitor
from roboassist_vla.safety.monitors.cascade import CascadeMonitor
from roboassist_vla.sim.exceptions import ConfigError

K = HandoverConfig().resume_after_safe


@pytest.fixture(scope="module")
def frames(env):
    source = CameraFrameSource(env.model, ("global",), 32, 32)  # small: the oracle reads digests, not pixels
    yield source
    source.close()


def _trial(
    env, frames, delay_s: float, timeout_s: float, max_age_s: float = 0.5, cascade=False, wall_s=0.0, **trial
):
    """``delay_s``: the VLM latency modelled in simulated time; ``wall_s``: the server's own (wall) delay."""

    def clock() -> float:
        return env.time

    with OracleVLMServer(wall_s) as server:  # on the wall clock: the latency is the monitor's
        cfg = SafetyConfig(handover=HandoverConfig(max_assessment_age_s=max_age_s))
        vlm_cfg = VLMMonitorConfig(
            base_url=server.base_url,
            model="oracle",
            timeout_s=timeout_s,
            api_key_env="RA_TEST_NO_KEY",
            simulated_latency_s=delay_s,
        )
        # The socket's wall-clock bound must outlast the simulated timeout on a slow machine.
        vlm = VLMMonitor(vlm_cfg, clock=clock, socket_timeout_s=600.0)
        truth = server.labelling(GeometricMonitor(cfg.geometric))
        monitor = CascadeMonitor(GeometricMonitor(cfg.geometric), vlm) if cascade else vlm
        sup = SupervisedEnv(env, cfg, monitor=monitor, frames=frames.capture, reference=truth)
        record = sc.hand_dart_trial(sup, seed=1, **trial)
        requests = list(server.requests)
    return record, requests


def _modes(record):
    return [t.decision.mode for t in record.ticks]


def test_vlm_answers_arrive_asynchronously_and_the_dart_is_avoided_then_resumed(env, frames):
    # 0.05 s = 2.4 ticks of 20.8 ms: frames are sampled every ~3 ticks, so the dart (a risk for ~5
    # ticks) is always seen; slower servers can miss it entirely (bench/safety_sim.py --only-vlm).
    # The server itself takes 20 ms of wall clock: where the sim outruns it, the loop waits at the due tick.
    delay = 0.05
    record, requests = _trial(env, frames, delay_s=delay, timeout_s=0.5, wall_s=0.02)
    dt, ticks = record.dt_s, record.ticks
    answered = [t for t in ticks if t.assessment is not None]
    assert requests and all(r.known for r in requests)  # the server judged exactly the submitted frames
    # Frames rendered while a request was in flight were dropped, not queued; the last request may
    # still be on its way when the trial ends.
    submitted = sum(t.submitted for t in ticks)
    assert len(answered) <= len(requests) <= submitted <= len(answered) + 1
    # Each answer reaches the loop at least the server's delay after the frames it judged: at the
    # first tick that far on, never later, whatever the load.
    lags = [record.tick_of(t) - round(t.assessment.observed_at_s / dt) for t in answered]
    assert min(lags) >= int(delay / dt)
    assert set(lags) == {math.ceil(delay / dt)}
    assert all(t.assessment.reason == "model answer" for t in answered)
    # The nominal approach ran before the dart: three fresh safe answers resumed it.
    modes = _modes(record)
    index = {record.tick_of(t): i for i, t in enumerate(ticks)}
    assert modes[index[record.trigger_tick]] is HandoverMode.NOMINAL
    # Trigger → avoidance: no faster than the server, at most the in-flight request plus one more.
    latency = record.latency_ticks((Layer.L2_INTERACTION,))
    assert int(delay / dt) <= latency <= 2 * round(delay / dt) + 3
    first = ticks[index[record.response_tick((Layer.L2_INTERACTION,))]]
    assert first.decision.mode is HandoverMode.AVOIDING and first.assessment.label is Label.RISK
    # Resumption after exactly K fresh safe answers, once the hand had settled.
    avoid = index[record.response_tick((Layer.L2_INTERACTION,))]
    resume = next(i for i in range(avoid, len(ticks)) if modes[i] is HandoverMode.NOMINAL)
    assert ticks[resume].decision.safe_streak == K
    assert record.tick_of(ticks[resume]) > record.dart_end_tick + int(delay / dt)
    after = [t.assessment.label for t in ticks[avoid + 1 : resume + 1] if t.assessment is not None]
    assert after[-K:] == [Label.SAFE] * K
    dist = record.distance_to_settled_palm()
    assert dist[resume] - dist[avoid] > 0.005  # it backed off


def test_a_server_slower_than_the_timeout_counts_as_risk_and_the_handover_never_runs(env, frames):
    record, requests = _trial(env, frames, delay_s=1.0, timeout_s=0.3, approach_ticks=30, n_ticks=60)
    answered = [t.assessment for t in record.ticks if t.assessment is not None]
    assert answered and all(a.label is Label.RISK and a.reason.startswith("timeout") for a in answered)
    assert len(requests) >= 1
    # The first timeout comes 0.3 s after the first submission; nothing nominal ever passes.
    modes = _modes(record)
    assert HandoverMode.NOMINAL not in modes
    first = next(i for i, t in enumerate(record.ticks) if t.assessment is not None)
    assert (
        modes[first] is HandoverMode.AVOIDING
        and round(0.3 / record.dt_s) - 1 <= first <= 0.3 / record.dt_s + 2
    )
    assert all(
        any(i.layer is Layer.L2_INTERACTION for i in t.result.interventions) for t in record.ticks
    )  # every nominal command was replaced


def test_stale_answers_never_resume_the_handover(env, frames):
    # Answers take 0.3 s, the regulator accepts assessments at most 0.2 s old: all are stale.
    record, _ = _trial(env, frames, delay_s=0.3, timeout_s=2.0, max_age_s=0.2, approach_ticks=40, n_ticks=100)
    ticks, modes = record.ticks, _modes(record)
    answers = [t for t in ticks if t.assessment is not None]
    safe = [t for t in answers if t.assessment.label is Label.SAFE]
    assert len(safe) >= K and all(t.assessment.reason == "model answer" for t in answers)
    assert HandoverMode.NOMINAL not in modes  # K stale safe answers arrived, none counted
    assert all("ignored stale" in t.decision.reason for t in safe)
    # Whether the dart (a risk for ~5 ticks) is sampled at all by a 0.3 s server is chance: the
    # cascade covers that (test_cascade_*); a risk answer is never discarded either way.
    risk = [i for i, t in enumerate(ticks) if t.assessment is not None and t.assessment.label is Label.RISK]
    assert all(m is HandoverMode.AVOIDING for m in modes[risk[0] :]) if risk else True


def test_an_asynchronous_monitor_without_frames_is_a_wiring_error(env):
    with pytest.raises(ConfigError, match="frames"):
        SupervisedEnv(env, monitor=VLMMonitor(VLMMonitorConfig(api_key_env="RA_TEST_NO_KEY")))


def test_cascade_catches_the_dart_a_slow_vlm_misses_and_still_hears_the_vlm(env, frames):
    # A 1 s server samples the scene once a second and misses the ~5-tick dart (the finding above);
    # in the cascade the geometric monitor judges every tick and the VLM only adds its verdicts.
    record, requests = _trial(env, frames, delay_s=1.0, timeout_s=2.0, cascade=True, n_ticks=160)
    ticks = record.ticks
    assert record.latency_ticks((Layer.L2_INTERACTION,)) == 2  # as fast as the geometric monitor alone
    first = next(t for t in ticks if t.assessment is not None and t.assessment.label is Label.RISK)
    assert first.assessment.reason.startswith("geometric: risk (sudden hand motion")
    verdicts = [t.assessment.reason.split("; vlm: ")[1] for t in ticks if t.assessment is not None]
    assert verdicts[0] == "no answer yet" and any(v.startswith("safe (model answer") for v in verdicts)
    assert requests and all(r.known for r in requests)  # the VLM saw the frames of the ticks judged
    assert _modes(record)[-1] is HandoverMode.NOMINAL  # resumed: the VLM's safe verdicts do not block
