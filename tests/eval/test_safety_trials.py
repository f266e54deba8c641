"""The VLM dart trial models the VLM's latency in simulated time: same seed, same trial, loaded or not.

The oracle server answers at once and the monitor releases each answer ``delay`` simulated seconds
after its frames, so how fast this machine steps the simulation (here: slowed by a thread that
competes for the interpreter, as the HTTP server's threads do) changes no tick of the trial.
"""

import math
import threading

import pytest

from roboassist_vla.eval.safety_trials import vlm_dart_trial
from roboassist_vla.perception.interaction_classifier.frames import CameraFrameSource
from roboassist_vla.runtime import safety_scenarios as sc

DELAY_S = 0.1  # 4.8 ticks of 20.8 ms: every answer reaches the loop 5 ticks after its frames


@pytest.fixture(scope="module")
def env():
    env = sc.make_env()
    yield env
    env.close()


@pytest.fixture(scope="module")
def source(env):
    source = CameraFrameSource(env.model, ("global",), 32, 32)  # the oracle reads digests, not pixels
    yield source
    source.close()


def _burn(stop: threading.Event) -> None:
    # Pure bytecode: holds the GIL in every switch interval, delaying the loop and the HTTP threads.
    while not stop.is_set():
        pass


def test_the_same_seed_gives_the_same_vlm_trial_under_load(env, source):
    idle = vlm_dart_trial(env, source, DELAY_S, seed=3)
    stop = threading.Event()
    burner = threading.Thread(target=_burn, args=(stop,), daemon=True)
    burner.start()
    try:
        loaded = vlm_dart_trial(env, source, DELAY_S, seed=3)
    finally:
        stop.set()
        burner.join()
    assert loaded == idle  # every answer's tick and label, the response, the resumption
    assert idle.latency_ticks is not None and idle.risk_frame_sent and idle.resumed
    lags = {reached - judged for reached, judged, _ in idle.answers}
    assert lags == {math.ceil(DELAY_S / idle.dt_s)}
    assert {label for *_, label in idle.answers} == {"safe", "risk"}
