"""Constants of the geometric L2 monitor (speed-and-separation form), each with its source.

A plain dataclass validated in ``__post_init__`` like :mod:`roboassist_vla.safety.config`; it nests
under ``SafetyConfig.geometric``, so every field is a ``--safety.geometric.<field>`` flag. SI units.

Protective separation after ISO/TS 15066:2016 §5.5.4.2.3, Eq. (1), for a surgeon part h and a
robot part r, with v_h the surgeon part's speed towards the robot part and v_r the robot part's
speed towards the surgeon part (both measured every tick, clipped at 0; m/s):

    S_p = v_h·(T_r + T_s) + v_r·T_r + v_r²/(2·a_s) + C + Z_d + Z_r,      T_s = ‖v_robot‖ / a_s

* T_r = ``reaction_time_s`` (0.1 s): a motion that starts after frame k is seen at frame k + 1
  (33 ms at 30 Hz, the velocity is a one-frame difference) and the avoidance is commanded on that
  tick; the demo measures 2 ticks = 67 ms from trigger to avoidance. 0.1 s rounds that up with one
  50 Hz control tick to spare (the value L1's ``NavigationConfig.reaction_time_s`` also uses).
* a_s = ``arm_decel_mps2`` (2.0 m/s²): deceleration of the G1's hand when L2 stops it. An
  assumption (not yet measured): the arm is position-controlled and a new joint target is held at
  the next 2 ms physics step, so the PD stops a 0.25 m/s hand (the expert's top speed) within about
  0.1 s, i.e. > 2.5 m/s²; 2.0 keeps a margin. T_s follows from it per tick.
* v_h is *measured* (ISO/TS 15066 §5.5.4.2.3 allows a monitored speed; only an unmonitored one must
  be taken as ISO 13855's 1.6 m/s walking / 2.0 m/s arm speed). A part that accelerates is seen at the
  next frame, which T_r covers.
* C = ``intrusion_m`` (0.0 m): ISO 13855's intrusion distance is the reach of a body part past the
  detection zone; here every limb segment, hands and fingers included, is a tracked capsule of its
  own, so no part reaches past what is measured.
* Z_d = ``human_uncertainty_m`` (0.02 m): position error of the surgeon's capsules. In simulation
  they are the surgeon's collision geoms (exact; the palm box is enclosed by its capsule); 2 cm is the
  joint error of a marker or depth body tracker on hardware (raise it for a worse tracker).
* Z_r = ``robot_uncertainty_m`` (0.01 m): the robot's capsules are its finger collision capsules, or
  enclose its links (upper arm, forearm, palm); 1 cm covers joint-offset calibration at arm's length.

The surgeon's body and the non-receiving arm and hand must keep S_p from every robot part
(speed-and-separation monitoring). The receiving hand and forearm are the handover target, a
power-and-force-limited contact zone (ISO/TS 15066 §5.5.5): no distance rule while the hand presents,
judged instead by

* ``receiving_contact_speed_mps`` (0.75 m/s): the largest closing speed at which the two hands may
  meet, the transient-contact limit of ISO/TS 15066 Annex A, Eq. (A.6), v = F / √(μ·k), with the hand
  region of Table A.2 (F = 140 N quasi-static, k = 75 N/mm), the hand's effective mass 0.6 kg
  (Table A.3) and the G1 arm's effective mass M/2 + payload ≈ 1.45 kg, μ = 0.42 kg: 0.78 m/s, rounded
  down. Closing faster than this while contact is due within T_r + T_s is a risk (an approach);
* the posture ``presenting_max_tilt_rad`` (0.6 rad ≈ 34°): the receiving forearm and palm are held out
  level, palm up; a limb tilted further from level is not presenting (raised, pulled back, reaching
  over) and is protected like the body. 34° is about the friction angle atan(0.7) past which an
  object lying on a gloved palm slides off, so a hand tilted further cannot be receiving;
* the steadiness ``presenting_max_speed_mps`` (0.2 m/s): a hand held out to receive is held still
  (the scripted receiving pose sways at a few cm/s); a hand moving faster is on its way somewhere
  (extending, returning after a flinch, reaching) and is protected like the body until it settles.

Whatever the distance rule, any surgeon hand moving faster than ``sudden_hand_speed_mps`` (1.0 m/s;
a deliberate reach-to-grasp stays below, ISO 13855 assumes 2.0 m/s for an arm thrust) within
``near_distance_m`` (0.5 m, an arm's length) of a robot part is the paper's "sudden hand motion".
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from roboassist_vla.safety.exceptions import InvalidConfigError


@dataclass
class SpeedSeparationConfig:
    """Thresholds of :class:`~roboassist_vla.safety.monitors.geometric.GeometricMonitor` (see above)."""

    reaction_time_s: float = 0.1
    arm_decel_mps2: float = 2.0
    intrusion_m: float = 0.0
    human_uncertainty_m: float = 0.02
    robot_uncertainty_m: float = 0.01
    receiving_contact_speed_mps: float = 0.75
    presenting_max_tilt_rad: float = 0.6
    presenting_max_speed_mps: float = 0.2
    sudden_hand_speed_mps: float = 1.0
    near_distance_m: float = 0.5

    def __post_init__(self) -> None:
        for name in ("reaction_time_s", "intrusion_m", "human_uncertainty_m", "robot_uncertainty_m"):
            self._check(name, 0.0, False, math.inf, ">= 0 and finite")
        for name in (
            "arm_decel_mps2",
            "receiving_contact_speed_mps",
            "sudden_hand_speed_mps",
            "near_distance_m",
        ):
            self._check(name, 0.0, True, math.inf, "> 0 and finite")
        self._check("presenting_max_tilt_rad", 0.0, False, math.pi / 2 + 1e-12, "in [0, π/2]")

    def _check(self, name: str, low: float, strict: bool, high: float, requirement: str) -> None:
        value = getattr(self, name)
        number = isinstance(value, (int, float)) and not isinstance(value, bool)
        # Written so that NaN fails every comparison: a NaN threshold never passes.
        if not (number and (value > low if strict else value >= low) and value < high):
            raise InvalidConfigError(type(self).__name__, name, value, requirement)

    @property
    def static_margin_m(self) -> float:
        """C + Z_d + Z_r (m): the protective separation when neither side moves."""
        return self.intrusion_m + self.human_uncertainty_m + self.robot_uncertainty_m
