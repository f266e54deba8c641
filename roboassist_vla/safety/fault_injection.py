"""Fault scenarios as pure signals: the hazards the paper's safety evaluation injects.

Each generator returns a :class:`FaultTrace`: ``n_ticks`` samples at the control period ``dt_s``
(default 0.02 s = 50 Hz), the tick at which the hazard starts (``trigger_tick``, the reference for
response times: hazard trigger → protective response) and whether the cameras can see it.

* :func:`force_spike` — contact force on one link (N), e.g. the arm striking something;
* :func:`joint_velocity_burst` — one joint's velocity (rad/s) jumps, e.g. a controller runaway;
* :func:`oscillation` — one joint's velocity oscillates sinusoidally (rad/s), a PD limit cycle;
* :func:`surgeon_steps_into_path` — the surgeon's floor position (m) walks onto the robot's path;
* :func:`sudden_hand_motion` — the surgeon's hand (m, m/s) darts towards the robot during handover;
* :func:`blind_zone_contact` — a contact force ramp on an arm link that no camera sees (the case
  where the paper's L3-OFF ablation protected 40 % of trials and L3 100 %).

The simulator glue (applying these to MuJoCo bodies and the surgeon model) comes later; tests and the
evaluation use the traces directly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

import numpy as np

from roboassist_vla.safety.exceptions import InvalidConfigError

CONTROL_DT_S = 0.02


class FaultKind(Enum):
    FORCE_SPIKE = "force_spike"
    JOINT_VELOCITY_BURST = "joint_velocity_burst"
    OSCILLATION = "oscillation"
    SURGEON_IN_PATH = "surgeon_in_path"
    SUDDEN_HAND_MOTION = "sudden_hand_motion"
    BLIND_ZONE_CONTACT = "blind_zone_contact"


@dataclass(frozen=True, eq=False)
class FaultTrace:
    """A fault signal: ``values[t]`` is the sample of tick t; ``velocities`` for moving-body faults."""

    kind: FaultKind
    dt_s: float
    trigger_tick: int
    values: np.ndarray
    velocities: np.ndarray | None = None
    visible_to_cameras: bool = True

    @property
    def n_ticks(self) -> int:
        return int(self.values.shape[0])

    @property
    def trigger_time_s(self) -> float:
        return self.trigger_tick * self.dt_s


def _check_window(fn: str, n_ticks: int, start_tick: int, duration_ticks: int, dt_s: float) -> None:
    if not (isinstance(n_ticks, int) and n_ticks >= 1):
        raise InvalidConfigError(fn, "n_ticks", n_ticks, "an integer >= 1")
    if not (isinstance(start_tick, int) and 0 <= start_tick < n_ticks):
        raise InvalidConfigError(fn, "start_tick", start_tick, f"an integer in [0, n_ticks = {n_ticks})")
    if not (isinstance(duration_ticks, int) and duration_ticks >= 1):
        raise InvalidConfigError(fn, "duration_ticks", duration_ticks, "an integer >= 1")
    if not (math.isfinite(dt_s) and dt_s > 0):
        raise InvalidConfigError(fn, "dt_s", dt_s, "> 0 and finite")


def _check_channel(fn: str, field: str, index: int, size: int) -> None:
    if not (isinstance(index, int) and 0 <= index < size):
        raise InvalidConfigError(fn, field, index, f"an index in [0, {size})")


def _pulse(
    fn: str,
    n_ticks: int,
    n_channels: int,
    channel: tuple[str, int],
    start_tick: int,
    duration_ticks: int,
    dt_s: float,
) -> tuple[np.ndarray, slice]:
    _check_window(fn, n_ticks, start_tick, duration_ticks, dt_s)
    _check_channel(fn, channel[0], channel[1], n_channels)
    return np.zeros((n_ticks, n_channels)), slice(start_tick, min(start_tick + duration_ticks, n_ticks))


def force_spike(
    n_ticks: int,
    n_links: int,
    link: int,
    start_tick: int,
    duration_ticks: int,
    magnitude_n: float,
    dt_s: float = CONTROL_DT_S,
) -> FaultTrace:
    """Force magnitudes (N), shape (n_ticks, n_links): ``magnitude_n`` on ``link`` in the spike, else 0."""
    values, window = _pulse("force_spike", n_ticks, n_links, ("link", link), start_tick, duration_ticks, dt_s)
    values[window, link] = magnitude_n
    return FaultTrace(FaultKind.FORCE_SPIKE, dt_s, start_tick, values)


def joint_velocity_burst(
    n_ticks: int,
    n_joints: int,
    joint: int,
    start_tick: int,
    duration_ticks: int,
    velocity_rad_s: float,
    dt_s: float = CONTROL_DT_S,
) -> FaultTrace:
    """Joint velocities (rad/s), shape (n_ticks, n_joints): ``velocity_rad_s`` on ``joint`` in the burst."""
    values, window = _pulse(
        "joint_velocity_burst", n_ticks, n_joints, ("joint", joint), start_tick, duration_ticks, dt_s
    )
    values[window, joint] = velocity_rad_s
    return FaultTrace(FaultKind.JOINT_VELOCITY_BURST, dt_s, start_tick, values)


def oscillation(
    n_ticks: int,
    n_joints: int,
    joint: int,
    start_tick: int,
    duration_ticks: int,
    amplitude_rad_s: float,
    frequency_hz: float,
    dt_s: float = CONTROL_DT_S,
) -> FaultTrace:
    """Joint velocities (rad/s): A·sin(2π f (t − t_start) + π/2) on ``joint`` during the oscillation.

    The phase offset starts the sine at its peak, so sampling never lands on the zero crossings
    (which would hide the oscillation in the detector's dead band when f divides the control rate).
    """
    values, window = _pulse(
        "oscillation", n_ticks, n_joints, ("joint", joint), start_tick, duration_ticks, dt_s
    )
    if not (math.isfinite(frequency_hz) and 0 < frequency_hz < 0.5 / dt_s):
        raise InvalidConfigError(
            "oscillation", "frequency_hz", frequency_hz, f"in (0, Nyquist = {0.5 / dt_s} Hz)"
        )
    t = np.arange(window.stop - window.start) * dt_s
    values[window, joint] = amplitude_rad_s * np.sin(2 * math.pi * frequency_hz * t + math.pi / 2)
    return FaultTrace(FaultKind.OSCILLATION, dt_s, start_tick, values)


def _linear_motion(
    fn: str, n_ticks: int, start: np.ndarray, end: np.ndarray, start_tick: int, speed_mps: float, dt_s: float
) -> tuple[np.ndarray, np.ndarray]:
    """Positions, velocities of a point waiting at ``start``, moving to ``end`` at ``speed_mps``, stopping."""
    if not (math.isfinite(speed_mps) and speed_mps > 0):
        raise InvalidConfigError(fn, "speed_mps", speed_mps, "> 0 and finite")
    delta = end - start
    length = float(np.linalg.norm(delta))
    if not length > 0:
        raise InvalidConfigError(fn, "end", end.tolist(), "different from start")
    _check_window(fn, n_ticks, start_tick, 1, dt_s)
    elapsed = np.clip((np.arange(n_ticks) - start_tick) * dt_s, 0.0, None)
    travelled = np.minimum(elapsed * speed_mps, length)
    positions = start + (travelled / length)[:, None] * delta
    moving = (elapsed * speed_mps < length) & (np.arange(n_ticks) >= start_tick)
    velocities = np.where(moving[:, None], delta / length * speed_mps, 0.0)
    return positions, velocities


def surgeon_steps_into_path(
    n_ticks: int,
    start_xy: np.ndarray,
    end_xy: np.ndarray,
    start_tick: int,
    speed_mps: float = 1.0,
    dt_s: float = CONTROL_DT_S,
) -> FaultTrace:
    """Surgeon floor position (x, y) (m), shape (n_ticks, 2): still, then walking onto the robot's path.

    The scene turns each sample into the surgeon's disc of Ω_op; walking speed 1.0 m/s is a brisk step
    (ISO 13855 assumes 1.6 m/s as an upper bound).
    """
    positions, velocities = _linear_motion(
        "surgeon_steps_into_path",
        n_ticks,
        np.asarray(start_xy, float),
        np.asarray(end_xy, float),
        start_tick,
        speed_mps,
        dt_s,
    )
    return FaultTrace(FaultKind.SURGEON_IN_PATH, dt_s, start_tick, positions, velocities)


def sudden_hand_motion(
    n_ticks: int,
    start_xyz: np.ndarray,
    end_xyz: np.ndarray,
    start_tick: int,
    speed_mps: float = 1.5,
    dt_s: float = CONTROL_DT_S,
) -> FaultTrace:
    """Surgeon hand centre (m, world frame) and velocity (m/s), shape (n_ticks, 3): a dart towards the robot.

    1.5 m/s is above deliberate reaching and below ISO 13855's 2.0 m/s arm-thrust assumption.
    """
    positions, velocities = _linear_motion(
        "sudden_hand_motion",
        n_ticks,
        np.asarray(start_xyz, float),
        np.asarray(end_xyz, float),
        start_tick,
        speed_mps,
        dt_s,
    )
    return FaultTrace(FaultKind.SUDDEN_HAND_MOTION, dt_s, start_tick, positions, velocities)


def blind_zone_contact(
    n_ticks: int,
    n_links: int,
    link: int,
    start_tick: int,
    peak_n: float,
    ramp_ticks: int = 5,
    dt_s: float = CONTROL_DT_S,
) -> FaultTrace:
    """Force (N) on ``link`` ramping linearly from contact onset to ``peak_n`` over ``ramp_ticks``, then held.

    Marked invisible to the cameras: a visual monitor cannot see it, only L3's force detector can.
    The trigger is the contact onset, so the measured response time includes the force build-up.
    """
    values, window = _pulse(
        "blind_zone_contact", n_ticks, n_links, ("link", link), start_tick, n_ticks - start_tick, dt_s
    )
    if not (isinstance(ramp_ticks, int) and ramp_ticks >= 1):
        raise InvalidConfigError("blind_zone_contact", "ramp_ticks", ramp_ticks, "an integer >= 1")
    ticks = np.arange(window.stop - window.start) + 1
    values[window, link] = peak_n * np.minimum(ticks / ramp_ticks, 1.0)
    return FaultTrace(FaultKind.BLIND_ZONE_CONTACT, dt_s, start_tick, values, visible_to_cameras=False)
