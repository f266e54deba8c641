"""The demo's handover phase: scripted handover expert under L3 + L2, the surgeon's hand flinches once;
Rerun recording under ``handover/`` at a small log render size.

L2 here is the geometric monitor (deterministic, and no CNN or frames per tick keep the test short). The
demo runs the learned monitor on the
same path (``HandoverEpisodeConfig.monitor``), ``tests/runtime/test_supervised_frames.py`` covers it in
the loop."""

import pytest

from roboassist_vla.runtime.handover_episode import (
    HandoverEpisodeConfig,
    report_section,
    run_handover_episode,
)
from roboassist_vla.safety.config import HandoverConfig
from roboassist_vla.sim.exceptions import ConfigError
from roboassist_vla.sim.rendering import RenderConfig
from roboassist_vla.viz import RolloutLogger
from roboassist_vla.viz.rrd_summary import logged_rows

K = HandoverConfig().resume_after_safe


@pytest.fixture(scope="module")
def episode(tmp_path_factory):
    # 6 s: the expert holds back until the palm is offered (~2.5 s), rises to its standoff and waits
    # there from ~4 s (the flinch is due then); with 4 s it never reached the wait.
    cfg = HandoverEpisodeConfig(
        monitor="geometric", timeout_s=6.0, render=RenderConfig(width=48, height=36), log_every_ticks=10
    )
    rrd = tmp_path_factory.mktemp("handover") / "handover.rrd"
    with RolloutLogger(rrd_path=rrd, cameras=cfg.cameras) as log:
        report = run_handover_episode(cfg, log)
    return cfg, report, rrd


def test_l2_interrupts_the_flinch_backs_off_and_resumes_after_k_fresh_safe_assessments(episode):
    cfg, report, _ = episode
    assert report.dart_trigger_tick is not None  # the flinch happened while the expert waited
    assert report.response_tick is not None
    # The hand first moves in tick trigger + 1 and is seen at the next L2 read (67 ms at 30 Hz).
    assert report.response_tick - report.dart_trigger_tick == 2
    # Before the flinch L2 only stops for real risks (the surgeon's hand sweeping past the robot at
    # > 1 m/s while extending it): the acting monitor is the ground truth here, so no false alarm.
    assert report.learned_vs_geometric["fp"] == 0 and report.learned_vs_geometric["fn"] == 0
    assert not any("false alarm" in note for note in report.notes)
    assert report.resume_tick is not None and report.resume_streak == K
    assert report.resume_tick - report.response_tick >= K  # K fresh safe ticks after the risk
    assert report.backoff_m > 0.02  # the hand retreated from the surgeon's
    assert report.l3_latched_ticks == 0
    # The outcome is reported as it was (the delivery does not complete: see the demo report).
    text = report_section(report, cfg)
    assert ("| outcome | delivered" if report.delivered else "| outcome | NOT delivered") in text


def test_the_phase_is_logged_on_its_own_timelines_and_reported(episode):
    cfg, report, rrd = episode
    rows = logged_rows(rrd)
    for entity in ("/handover/l2/mode", "/handover/l2/learned_risk", "/handover/l2/geometric_risk",
                   "/handover/cameras/global", "/handover/events"):  # fmt: skip
        assert rows[entity] > 0, entity
    assert rows["/handover/l2/mode"] == report.ticks
    text = report_section(report, cfg)
    assert "## Handover phase" in text and f"after {K} fresh safe" in text


@pytest.mark.parametrize(("field", "value"), [("dart_speed_mps", 0.0), ("log_every_ticks", 0), ("fps", 0)])
def test_bad_config_names_the_field(field, value):
    with pytest.raises(ConfigError, match=field):
        HandoverEpisodeConfig(**{field: value})
