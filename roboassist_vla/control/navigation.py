"""Walk to a planar goal pose (x, y, yaw) with closed-loop position and heading control.

The locomotion policy tracks velocity commands only approximately (it walks ~75% of the commanded
speed, drifts sideways, turns on the spot), so open-loop commands miss a table by decimetres. The
follower closes the loop on the measured pelvis pose at every 50 Hz tick, in two regimes:

* **far** (distance > ``approach_radius``): steer toward the next waypoint, yaw rate = k_yaw * bearing
  error, forward speed shaped by cos(bearing error) so the robot turns before it walks;
* **near**: holonomic alignment, (vx, vy) = k_pos * position error in the robot frame, yaw rate
  toward the goal heading.

The robot stops stepping once within ``stop_band`` of the tolerances and resumes only when it drifts
out of them; arrival is ``settle_ticks`` stand-still ticks in a row within tolerance. Every command
goes out through the whole-body controller, i.e. through its safety regulator hook. Waypoints (e.g.
around tables) come from the caller; the follower does not plan.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import mujoco

from roboassist_vla.control.exceptions import ControlConfigError, NavigationFailed
from roboassist_vla.control.locomotion_policy import STAND_STILL, VelocityCommand
from roboassist_vla.control.whole_body_controller import BaseState, WholeBodyCommand, WholeBodyController


@dataclass(frozen=True)
class Pose2D:
    """A planar pose in the world: x, y (m), yaw about +z (rad)."""

    x: float
    y: float
    yaw: float


def wrap_angle(angle: float) -> float:
    """``angle`` in [-pi, pi)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


@dataclass
class NavigationConfig:
    """Gains (1/s), speed limits (m/s, rad/s) and arrival tolerances (m, rad) of the follower."""

    max_speed: float = 0.5
    max_lateral_speed: float = 0.25
    max_yaw_rate: float = 0.6
    k_pos: float = 1.2
    k_yaw: float = 1.5
    approach_radius: float = 0.35
    waypoint_radius: float = 0.25
    position_tolerance: float = 0.05
    heading_tolerance: float = math.radians(5.0)
    settle_ticks: int = 50
    stop_band: float = 0.5  # stop stepping once within this fraction of both tolerances
    # The policy ignores commands below 0.01 (stand-still); a floor keeps small corrections alive.
    min_speed: float = 0.05

    def __post_init__(self) -> None:
        for name in ("max_speed", "max_lateral_speed", "max_yaw_rate", "k_pos", "k_yaw", "approach_radius",
                     "waypoint_radius", "position_tolerance", "heading_tolerance"):  # fmt: skip
            if not getattr(self, name) > 0.0:
                raise ControlConfigError(f"navigation.{name}", getattr(self, name), "> 0")
        if not 0.0 < self.stop_band <= 1.0:
            raise ControlConfigError("navigation.stop_band", self.stop_band, "in (0, 1]")
        if self.settle_ticks < 1:
            raise ControlConfigError("navigation.settle_ticks", self.settle_ticks, ">= 1")
        if not 0.0 <= self.min_speed < self.max_lateral_speed:
            raise ControlConfigError("navigation.min_speed", self.min_speed, "in [0, max_lateral_speed)")


@dataclass
class NavigationResult:
    """How a walk ended: arrived or not, final errors (m, rad), time taken (s), ticks run."""

    arrived: bool
    position_error: float
    heading_error: float
    duration: float
    ticks: int
    path: list[tuple[float, float, float]] = field(default_factory=list)


class PathFollower:
    """Velocity commands driving the base through ``waypoints`` to ``goal`` (stateful)."""

    def __init__(
        self, goal: Pose2D, waypoints: Sequence[tuple[float, float]] = (), cfg: NavigationConfig | None = None
    ):
        self.cfg = cfg or NavigationConfig()
        self.goal = goal
        self.waypoints = list(waypoints)
        self._settled = 0
        self._holding = False

    def errors(self, state: BaseState) -> tuple[float, float]:
        """Distance to the goal (m) and heading error (rad)."""
        return math.hypot(self.goal.x - state.x, self.goal.y - state.y), wrap_angle(self.goal.yaw - state.yaw)

    @property
    def arrived(self) -> bool:
        return self._settled >= self.cfg.settle_ticks

    def command(self, state: BaseState) -> VelocityCommand:
        """The nominal velocity command for ``state`` (before the safety regulator)."""
        cfg = self.cfg
        while (
            self.waypoints
            and math.hypot(self.waypoints[0][0] - state.x, self.waypoints[0][1] - state.y)
            < cfg.waypoint_radius
        ):
            self.waypoints.pop(0)
        distance, heading_error = self.errors(state)
        # Hysteresis: stop only well inside the tolerance (the robot coasts a few cm after it stops
        # stepping), and resume only once it has drifted out of the tolerance itself.
        band = 1.0 if self._holding else cfg.stop_band
        self._holding = (
            distance < band * cfg.position_tolerance and abs(heading_error) < band * cfg.heading_tolerance
        )
        self._settled = self._settled + 1 if self._holding else 0
        if self._holding:
            return STAND_STILL
        target = self.waypoints[0] if self.waypoints else (self.goal.x, self.goal.y)
        dx, dy = target[0] - state.x, target[1] - state.y
        if self.waypoints or distance > cfg.approach_radius:
            bearing = wrap_angle(math.atan2(dy, dx) - state.yaw)
            speed = min(cfg.max_speed, cfg.k_pos * math.hypot(dx, dy)) * max(0.0, math.cos(bearing)) ** 2
            yaw_rate = _clip(cfg.k_yaw * bearing, cfg.max_yaw_rate)
            return VelocityCommand(speed, 0.0, yaw_rate)
        c, s = math.cos(state.yaw), math.sin(state.yaw)
        ex, ey = c * dx + s * dy, -s * dx + c * dy  # position error in the robot frame
        vx, vy = _floor(cfg.k_pos * ex, cfg.min_speed), _floor(cfg.k_pos * ey, cfg.min_speed)
        if abs(ex) < cfg.position_tolerance / 2:
            vx = 0.0
        if abs(ey) < cfg.position_tolerance / 2:
            vy = 0.0
        yaw_rate = 0.0 if abs(heading_error) < cfg.heading_tolerance / 2 else cfg.k_yaw * heading_error
        yaw_rate = _floor(yaw_rate, cfg.min_speed) if yaw_rate else 0.0
        return VelocityCommand(
            _clip(vx, cfg.max_speed), _clip(vy, cfg.max_lateral_speed), _clip(yaw_rate, cfg.max_yaw_rate)
        )


def _clip(value: float, limit: float) -> float:
    return max(-limit, min(limit, value))


def _floor(value: float, minimum: float) -> float:
    """``value`` with its magnitude raised to at least ``minimum`` (sign kept)."""
    return math.copysign(max(abs(value), minimum), value)


def go_to(
    controller: WholeBodyController,
    data: mujoco.MjData,
    goal: Pose2D,
    waypoints: Sequence[tuple[float, float]] = (),
    cfg: NavigationConfig | None = None,
    timeout: float = 20.0,
    upper_body: WholeBodyCommand | None = None,
    strict: bool = False,
    on_tick: Callable[[], None] | None = None,
) -> NavigationResult:
    """Walk the robot of ``controller`` to ``goal``, holding the arm/hand targets of ``upper_body``;
    ``on_tick`` runs after every 50 Hz tick (e.g. the surgeon's animation, cameras, logging).

    Raises:
        NavigationFailed: with ``strict``, when ``timeout`` (s of simulated time) passes first.
        RobotFell: the robot fell on the way.
    """
    follower = PathFollower(goal, waypoints, cfg)
    hold = upper_body or WholeBodyCommand()
    start, ticks = data.time, 0
    path: list[tuple[float, float, float]] = []
    while data.time - start < timeout and not follower.arrived:
        state = controller.base_state(data)
        path.append((state.x, state.y, state.yaw))
        command = WholeBodyCommand(follower.command(state), hold.joint_targets, hold.hand_targets)
        controller.step(data, command)
        ticks += 1
        if on_tick is not None:
            on_tick()
    distance, heading_error = follower.errors(controller.base_state(data))
    result = NavigationResult(follower.arrived, distance, heading_error, data.time - start, ticks, path)
    if strict and not result.arrived:
        raise NavigationFailed((goal.x, goal.y, goal.yaw), distance, heading_error, result.duration)
    return result
