"""Log a rollout to Rerun: to an ``.rrd`` file (headless) or a spawned/connected viewer.

Entity layout (stable, so recordings from different tools line up in one viewer):

    cameras/<name>              RGB frames (``observation.images.<name>``)
    robot/joints/<joint>/q      joint positions, rad
    robot/joints/<joint>/qd     joint velocities, rad/s
    robot/base                  base position trail in the world frame, m
    <any>/...                   scalars and text events (planner, safety) logged by their owners

Two timelines: ``sim_time`` (seconds of simulated time) and ``step`` (control step index).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import rerun as rr
import rerun.blueprint as rrb


def default_blueprint(cameras: Sequence[str]) -> rrb.Blueprint:
    """Camera streams in a grid above the joint-state time series."""
    return rrb.Blueprint(
        rrb.Vertical(
            rrb.Grid(*[rrb.Spatial2DView(origin=f"cameras/{c}", name=c) for c in cameras]),
            rrb.TimeSeriesView(origin="robot/joints", name="joint positions"),
            row_shares=[3, 2],
        ),
        collapse_panels=True,
    )


class RolloutLogger:
    """One Rerun recording of one rollout.

    Args:
        application_id: Rerun application id (groups recordings in the viewer).
        rrd_path: write to this ``.rrd`` file; ``None`` streams to a viewer spawned with ``spawn``.
        recording_id: fixes the recording id, e.g. to the episode seed, for reproducible files.
        cameras: camera names, used for the default blueprint.
        spawn: start a native viewer (needs a display); ignored when ``rrd_path`` is set.
        jpeg_quality: camera frames are JPEG-compressed at this quality (1-100); ``None`` logs raw
            pixels (a 640x480 stream is ~27 MB/s raw, ~1 MB/s as JPEG).
    """

    def __init__(
        self,
        application_id: str = "roboassist",
        rrd_path: Path | None = None,
        recording_id: str | None = None,
        cameras: Sequence[str] = (),
        spawn: bool = False,
        jpeg_quality: int | None = 85,
    ) -> None:
        self.jpeg_quality = jpeg_quality
        self.rrd_path = Path(rrd_path) if rrd_path is not None else None
        self.stream = rr.RecordingStream(application_id, recording_id=recording_id)
        blueprint = default_blueprint(cameras) if cameras else None
        if self.rrd_path is not None:
            self.rrd_path.parent.mkdir(parents=True, exist_ok=True)
            self.stream.save(self.rrd_path, default_blueprint=blueprint)
        elif spawn:
            self.stream.spawn(default_blueprint=blueprint)

    def set_time(self, sim_time_s: float, step: int) -> None:
        self.stream.set_time("sim_time", duration=sim_time_s)
        self.stream.set_time("step", sequence=step)

    def log_images(self, images: Mapping[str, np.ndarray]) -> None:
        for name, image in images.items():
            frame = rr.Image(image)
            self.stream.log(
                f"cameras/{name}", frame if self.jpeg_quality is None else frame.compress(self.jpeg_quality)
            )

    def log_joints(self, names: Sequence[str], q: np.ndarray, qd: np.ndarray | None = None) -> None:
        for i, name in enumerate(names):
            self.stream.log(f"robot/joints/{name}/q", rr.Scalars(float(q[i])))
            if qd is not None:
                self.stream.log(f"robot/joints/{name}/qd", rr.Scalars(float(qd[i])))

    def log_base(self, trail_xyz: np.ndarray) -> None:
        """The base path so far, (N, 3) in the world frame."""
        self.stream.log("robot/base", rr.LineStrips3D([np.asarray(trail_xyz, dtype=np.float32)]))

    def log_scalar(self, path: str, value: float) -> None:
        self.stream.log(path, rr.Scalars(float(value)))

    def log_event(self, path: str, text: str, level: str = "INFO") -> None:
        self.stream.log(path, rr.TextLog(text, level=level))

    def close(self) -> None:
        self.stream.flush()
        if self.rrd_path is not None:
            self.stream.disconnect()

    def __enter__(self) -> RolloutLogger:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
