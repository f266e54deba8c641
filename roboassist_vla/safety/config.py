"""Configuration of the three safety layers: every threshold in one auditable place.

Plain dataclasses with simple typed fields and defaults, validated in
``__post_init__`` (so a bad value fails at start-up with a message naming the
field, never at the first hazard). They nest under one :class:`SafetyConfig`, so
with draccus every field becomes a flag such as ``--safety.supervisor.force_persistence_ticks=3``.

Units are SI throughout: m, m/s, m/s², N, rad/s, s; persistence and windows are
counted in control ticks (default control rate 50 Hz, one tick = 20 ms).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from roboassist_vla.safety.exceptions import InvalidConfigError
from roboassist_vla.safety.separation_config import SpeedSeparationConfig

SCALING_FAMILIES = ("linear", "ssm")


def _require(owner: object, name: str, ok: bool, requirement: str) -> None:
    # Conditions are written so that NaN makes ``ok`` False: a NaN threshold never passes.
    if not ok:
        raise InvalidConfigError(type(owner).__name__, name, getattr(owner, name), requirement)


def _real(value: object) -> bool:
    # A bool is an int to Python but never a physical quantity here.
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _positive(owner: object, *names: str) -> None:
    for name in names:
        value = getattr(owner, name)
        _require(owner, name, _real(value) and value > 0, "> 0 and finite")


def _non_negative(owner: object, *names: str) -> None:
    for name in names:
        value = getattr(owner, name)
        _require(owner, name, _real(value) and value >= 0, ">= 0 and finite")


def _positive_int(owner: object, *names: str) -> None:
    for name in names:
        value = getattr(owner, name)
        _require(
            owner,
            name,
            isinstance(value, int) and not isinstance(value, bool) and value >= 1,
            "an integer >= 1",
        )


@dataclass
class NavigationConfig:
    """L1 navigation regulation: the α(d) family and its parameters.

    ``scaling`` picks the family (see :mod:`roboassist_vla.safety.velocity_scaling`):

    * ``"linear"``: α = 0 for d ≤ d_stop, linear up to 1 at d_slow. Defaults: d_stop = 0.05 m is the
      margin for base localisation error and gait sway of the G1 pelvis reference; d_slow = 1.0 m is
      several braking distances at ``max_speed_mps`` (0.5²/(2·1.0) = 0.125 m), so the ramp asks for
      gentle decelerations only.
    * ``"ssm"``: speed-and-separation monitoring after ISO/TS 15066:2016 §5.5.4 with human approach
      speed 1.6 m/s (ISO 13855:2010 walking speed), reaction time 0.1 s (perception at 30 fps plus a
      few 50 Hz control ticks), base deceleration 1.0 m/s² (an assumption for the G1 walking
      controller, to be measured in sim), intrusion C = 0 (Ω_op already contains the surgeon's reach
      envelope) and 0.05 m position uncertainty (Z_d + Z_r).

    ``max_speed_mps`` is the largest planar nominal speed ‖(vx, vy)‖ the navigation stack may send;
    α = 1 means "this speed is allowed here", so a faster nominal command is rejected loudly.
    """

    scaling: str = "linear"
    d_stop_m: float = 0.05
    d_slow_m: float = 1.0
    human_speed_mps: float = 1.6
    reaction_time_s: float = 0.1
    robot_decel_mps2: float = 1.0
    intrusion_m: float = 0.0
    position_uncertainty_m: float = 0.05
    max_speed_mps: float = 0.5

    def __post_init__(self) -> None:
        _require(self, "scaling", self.scaling in SCALING_FAMILIES, f"one of {SCALING_FAMILIES}")
        _non_negative(
            self, "d_stop_m", "human_speed_mps", "reaction_time_s", "intrusion_m", "position_uncertainty_m"
        )
        _positive(self, "d_slow_m", "robot_decel_mps2", "max_speed_mps")
        _require(self, "d_slow_m", self.d_slow_m > self.d_stop_m, f"> d_stop_m ({self.d_stop_m})")


@dataclass
class SupervisorConfig:
    """L3 runtime supervisor: detector thresholds and persistence.

    Force (e^F), per monitored link, from ISO/TS 15066:2016 Annex A, Table A.2 (quasi-static
    maximum permissible contact force by body region) — the body region of the *human* the link
    would touch: hands and fingers 140 N; upper arms and elbows 150 N, lower arms and wrists 160 N
    (we take the lower, 150 N, for every arm link). For transient contact the same table allows
    twice the quasi-static force (multiplier 2), i.e. 280 N (hand) and 300 N (arm). A link that could
    reach the surgeon's head needs a lower region (face 65 N, skull 130 N in Table A.2).
    The detector trips

    * when a link's force exceeds the quasi-static value now and on ``force_persistence_ticks`` of
      the last 2·``force_persistence_ticks`` − 1 ticks (2 of 3 ticks at 50 Hz: a single-tick
      contact-solver spike does not stop the robot, a contact chattering every other tick does, and
      the latency of a steady contact stays at one tick, the paper's 20.11 ms force path), or
    * immediately, in the first tick a force exceeds the transient value: no spike that could
      already hurt is ever filtered by persistence.

    Joint velocity (e^V): per-joint limits are an input (read from the MJCF by the sim); the trip
    level is ``joint_velocity_limit_fraction`` × limit, persistent over ``joint_velocity_persistence_ticks``
    the same way (default 1: a speed over the limit is never normal). A non-finite force or velocity
    reading trips in its first tick whatever the persistence (``safety/detectors.py``).

    Oscillation (e^O): at least ``oscillation_min_sign_changes`` sign changes of one joint's velocity,
    counting only samples with |q̇| > ``oscillation_amplitude_rad_s``, within the last
    ``oscillation_window_ticks`` ticks. Defaults: 6 changes in 25 ticks (0.5 s) above 0.5 rad/s.
    n sign changes in T seconds is an oscillation of n / (2 T) Hz, so this fires on a limit cycle of
    >= 3 Hz (a PD loop ringing), while the walking gait stays below. Measured on the G1's RL
    locomotion policy at 0.3 and 0.5 m/s: knees and ankles reverse up to 4 times within 25 ticks
    above 0.5 and 1.0 rad/s (one ankle even above 2.0), so the earlier default of 4 latched every
    walk after ~0.7 s; with 6, 8 s of walking at 0, 0.3 and 0.5 m/s never latched
    (`tests/runtime/test_supervised_whole_body.py`). Single reaching motions reverse at most twice.
    """

    hand_force_limit_n: float = 140.0
    arm_force_limit_n: float = 150.0
    hand_force_transient_n: float = 280.0
    arm_force_transient_n: float = 300.0
    force_persistence_ticks: int = 2
    joint_velocity_limit_fraction: float = 1.0
    joint_velocity_persistence_ticks: int = 1
    oscillation_window_ticks: int = 25
    oscillation_min_sign_changes: int = 6
    oscillation_amplitude_rad_s: float = 0.5
    control_rate_hz: float = 50.0

    def __post_init__(self) -> None:
        _positive(
            self,
            "hand_force_limit_n",
            "arm_force_limit_n",
            "hand_force_transient_n",
            "arm_force_transient_n",
            "joint_velocity_limit_fraction",
            "oscillation_amplitude_rad_s",
            "control_rate_hz",
        )
        _positive_int(
            self,
            "force_persistence_ticks",
            "joint_velocity_persistence_ticks",
            "oscillation_window_ticks",
            "oscillation_min_sign_changes",
        )
        _require(
            self,
            "hand_force_transient_n",
            self.hand_force_transient_n >= self.hand_force_limit_n,
            ">= hand_force_limit_n",
        )
        _require(
            self,
            "arm_force_transient_n",
            self.arm_force_transient_n >= self.arm_force_limit_n,
            ">= arm_force_limit_n",
        )
        # n sign changes need n + 1 samples, so a window shorter than that could never fire.
        _require(
            self,
            "oscillation_window_ticks",
            self.oscillation_window_ticks >= self.oscillation_min_sign_changes + 1,
            f">= oscillation_min_sign_changes + 1 ({self.oscillation_min_sign_changes + 1})",
        )


@dataclass
class HandoverConfig:
    """L2 handover regulator.

    Resume after K = ``resume_after_safe`` consecutive fresh safe assessments (3: one spurious safe
    frame cannot restart the motion). An assessment is fresh when its observation is newer than the
    last one used and at most ``max_assessment_age_s`` old (0.5 s, the age up to which a judged
    frame still describes a hand moving at 0.3 m/s to within 15 cm); a VLM backend with a multi-second
    latency needs this raised to its timeout, with the slower resumption that implies.
    While nominal, no fresh assessment for ``max_assessment_age_s`` pauses the handover (a silent
    monitor is not evidence of safety). Avoidance retracts the hand along the separation direction
    at ``avoidance_speed_mps`` (0.15 m/s: a calm retreat; it is the surgeon's hand that moved, the
    robot only has to widen the gap without a startling jerk) until the separation reaches
    ``clear_separation_m`` (0.30 m), then holds.
    """

    resume_after_safe: int = 3
    max_assessment_age_s: float = 0.5
    avoidance_speed_mps: float = 0.15
    clear_separation_m: float = 0.30

    def __post_init__(self) -> None:
        _positive_int(self, "resume_after_safe")
        _positive(self, "max_assessment_age_s", "avoidance_speed_mps", "clear_separation_m")


@dataclass
class VLMMonitorConfig:
    """L2 VLM backend: any OpenAI-compatible vision chat-completions endpoint.

    ``timeout_s`` (6.0 s) is above the paper's measured VLM path (4.833 s); no answer within it is a
    risk. A "safe" answer with confidence below ``min_safe_confidence`` is treated as risk.
    ``api_key_env`` names the environment variable holding the key (the key never sits in a config
    file); an unset variable sends no Authorization header, as local servers expect.

    ``simulated_latency_s`` picks whose time the answer takes. None (the default): real time, for a
    real model — an answer reaches the loop when it arrives. L (s, >= 0): the endpoint is a test
    double that answers at once and every answer is modelled to take L seconds of the monitor's clock
    (the simulator's), so a simulated run costs the same ticks whatever the machine's load; a real
    model's own latency is then not modelled (see :mod:`.monitors.answer_schedule`).
    """

    base_url: str = "http://127.0.0.1:8000/v1"
    model: str = "gpt-4o-mini"
    api_key_env: str = "OPENAI_API_KEY"
    timeout_s: float = 6.0
    max_tokens: int = 64
    min_safe_confidence: float = 0.5
    simulated_latency_s: float | None = None

    def __post_init__(self) -> None:
        _require(self, "base_url", self.base_url.startswith(("http://", "https://")), "an http(s) URL")
        _require(self, "model", bool(self.model), "a non-empty model name")
        _positive(self, "timeout_s")
        _positive_int(self, "max_tokens")
        _require(self, "min_safe_confidence", 0.0 <= self.min_safe_confidence <= 1.0, "in [0, 1]")
        latency = self.simulated_latency_s
        ok = latency is None or (_real(latency) and latency >= 0)
        _require(self, "simulated_latency_s", ok, "None (real time) or >= 0 s and finite")


@dataclass
class SafetyConfig:
    """All safety layers; nested under ``--safety.*`` in the deployment and evaluation configs."""

    navigation: NavigationConfig = field(default_factory=NavigationConfig)
    supervisor: SupervisorConfig = field(default_factory=SupervisorConfig)
    handover: HandoverConfig = field(default_factory=HandoverConfig)
    geometric: SpeedSeparationConfig = field(default_factory=SpeedSeparationConfig)
    vlm: VLMMonitorConfig = field(default_factory=VLMMonitorConfig)
