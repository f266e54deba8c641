"""Rerun recordings written headless and read back."""

import numpy as np

from roboassist_vla.viz import RolloutLogger
from roboassist_vla.viz.rrd_summary import logged_rows


def test_rollout_logger_writes_every_stream(tmp_path):
    path = tmp_path / "rollout.rrd"
    with RolloutLogger(rrd_path=path, recording_id="t", cameras=["head"]) as log:
        for step in range(4):
            log.set_time(step * 0.1, step)
            log.log_images({"head": np.full((16, 16, 3), 40 * step, np.uint8)})
            log.log_joints(["knee"], np.array([0.1 * step]), np.array([1.0]))
            log.log_scalar("safety/clearance_m", 1.0 - 0.1 * step)
        log.log_base(np.array([[0, 0, 0], [0.1, 0, 0]]))
        log.log_event("planner/events", "replanned at k*=2")
    rows = logged_rows(path)
    assert rows["/cameras/head"] == 4
    assert rows["/robot/joints/knee/q"] == 4 and rows["/robot/joints/knee/qd"] == 4
    assert rows["/safety/clearance_m"] == 4
    assert rows["/robot/base"] == 1 and rows["/planner/events"] == 1
