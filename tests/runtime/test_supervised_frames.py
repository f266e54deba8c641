"""The frames hook of ``SupervisedEnv``: rendered camera frames reach the L2 monitor each L2 tick.

Real rendering (offscreen MuJoCo) and the committed learned monitor; the handover task at 50 Hz.
"""

import numpy as np
import pytest

from roboassist_vla.perception.interaction_classifier.frames import CameraFrameSource, CameraMonitor
from roboassist_vla.runtime import safety_scenarios as sc
from roboassist_vla.runtime.supervised_control import SupervisedEnv
from roboassist_vla.safety.monitors import GeometricMonitor
from roboassist_vla.sim.exceptions import ConfigError

SHORT = {"approach_ticks": 10, "n_ticks": 24}  # dart after 10 handover ticks, 14 ticks after it


@pytest.fixture(scope="module")
def learned():
    from roboassist_vla.perception.interaction_classifier.monitor import LearnedMonitor

    return LearnedMonitor()


@pytest.fixture(scope="module")
def source(env, learned):
    height, width, _ = learned.image_shape
    source = CameraFrameSource(env.model, learned.cameras, width, height)
    yield source
    source.close()


def test_frames_reach_the_monitor_stamped_with_the_tick_as_through_the_camera_monitor(env, learned, source):
    learned.reset()
    sup = SupervisedEnv(env, monitor=learned, frames=source.capture, reference=GeometricMonitor())
    record = sc.hand_dart_trial(sup, **SHORT)
    for t in record.ticks:
        assert t.frames is not None and t.frames.timestamp_s == t.time_s
        assert set(t.frames.images) == set(learned.cameras)
        assert all(img.shape == learned.image_shape for img in t.frames.images.values())
        assert t.assessment.observed_at_s == t.time_s and t.assessment.source == "learned"
        assert t.reference is not None and t.reference.source == "geometric"
    # The frames change as the hand approaches and the surgeon's hand darts (they are rendered live).
    first, last = record.ticks[0].frames.images, record.ticks[-1].frames.images
    assert any(not np.array_equal(first[c], last[c]) for c in learned.cameras)
    # The hook replaces the CameraMonitor wrapper: the same seeded trial judged through it gives the
    # same answers tick by tick.
    learned.reset()
    wrapped = CameraMonitor(learned, source, env.data)
    again = sc.hand_dart_trial(SupervisedEnv(env, monitor=wrapped), **SHORT)
    assert [t.assessment.label for t in again.ticks] == [t.assessment.label for t in record.ticks]
    assert [t.decision.mode for t in again.ticks] == [t.decision.mode for t in record.ticks]


def test_l2_rate_below_the_control_rate_judges_every_nth_tick(env, learned, source):
    learned.reset()
    sup = SupervisedEnv(env, monitor=learned, frames=source.capture, l2_rate_hz=25.0)
    assert sup.l2_period_ticks == 2  # 48 Hz control (tick 10/480 s) at 25 Hz: every 2nd tick
    record = sc.hand_dart_trial(sup, **SHORT)
    judged = [t.assessment is not None for t in record.ticks]
    assert judged == [k % 2 == 0 for k in range(len(record.ticks))]
    assert all((t.frames is not None) == j for t, j in zip(record.ticks, judged, strict=True))
    # The regulator still steps every tick (staleness and avoidance run at the control rate).
    assert all(t.decision is not None for t in record.ticks)


@pytest.mark.parametrize("rate", [0.0, -5.0, 1000.0])
def test_an_l2_rate_outside_the_control_rate_is_refused(env, rate):
    with pytest.raises(ConfigError, match="l2_rate_hz"):
        SupervisedEnv(env, l2_rate_hz=rate)
