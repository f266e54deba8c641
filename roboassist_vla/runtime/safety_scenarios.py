"""The in-sim safety scenarios of issue 7, shared by ``tests/runtime`` and ``bench/safety_sim.py``.

All run in :class:`~roboassist_vla.envs.tasks.HandoverEnv` (fixed-base G1 holding gauze, facing the
surgeon, who turns and holds the right hand out palm-up; 50 Hz control, tick = 10/480 s ≈ 20.8 ms)
through :class:`~.supervised_control.SupervisedEnv`, with faults from :mod:`.sim_faults` driven by
the traces of :mod:`roboassist_vla.safety.fault_injection`:

* :func:`force_spike_trial` — a push on an arm link while the arm moves nominally;
* :func:`velocity_burst_trial` — a wrist-motor runaway while the arm moves nominally;
* :func:`hand_dart_trial` — the nominal handover approach, the surgeon's hand darts, settles;
* :func:`blind_zone_trial` — a contact force ramp at a random point on an arm link during the
  handover approach; L2 sees the contact only if a camera sees the point (:func:`~.sim_faults.point_visible`).

Ticks are counted on the env's clock (tick k runs from ``k·dt`` to ``(k+1)·dt``); a trace's
``trigger_tick`` is the tick whose physics first carries the fault. A response at tick k means the
command arbitrated at the start of tick k was protective (L3 hold or L2 avoidance), i.e. the latency
in ticks is k − trigger_tick and the first protective command acts during tick k.
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from roboassist_vla.envs.tasks import HandoverEnv
from roboassist_vla.runtime.interaction_state import InteractionStateReader
from roboassist_vla.runtime.sim_faults import (
    BlindZoneContact,
    ForceSpike,
    JointVelocityBurst,
    SimFault,
    SurgeonHandDart,
    point_visible,
    with_fault_hook,
)
from roboassist_vla.runtime.supervised_control import SupervisedEnv, SupervisedTick
from roboassist_vla.safety import fault_injection as fi
from roboassist_vla.safety.arbiter import Layer
from roboassist_vla.safety.command import MotionCommand
from roboassist_vla.safety.config import SafetyConfig
from roboassist_vla.safety.geometry import Capsule
from roboassist_vla.safety.handover_regulator import HandoverMode
from roboassist_vla.safety.interaction_monitor import BodyPart, InteractionState, PartKind

FaultableHandoverEnv = with_fault_hook(HandoverEnv)
SURGEON_READY_TICKS = 100  # 2.08 s: the surgeon has turned and holds the hand out ("receiving")
NOMINAL_EE_SPEED = 0.08  # m/s, the scripted nominal approach speed of the hand
PRESENT_STANDOFF = 0.14  # m: the hand presents the object this far from the surgeon's palm, robot side
BLIND_ZONE_LINKS = ("right_elbow_link", "right_shoulder_yaw_link", "right_wrist_roll_link",
                    "left_elbow_link", "left_shoulder_yaw_link")  # fmt: skip


def make_env() -> HandoverEnv:
    """The handover task at the supervisor's 50 Hz control rate, with the fault hook."""
    return FaultableHandoverEnv(obs_type="state", fps=50)


@dataclass
class TrialRecord:
    """One trial: ticks on the env clock, what the layers did, and the robot's motion."""

    dt_s: float
    trigger_tick: int
    ticks: list[SupervisedTick] = field(default_factory=list)
    site: list[np.ndarray] = field(default_factory=list)  # the hand's grasp site after each tick, m
    step_wall_s: list[float] = field(default_factory=list)  # wall time of each supervised step, s
    visible: bool | None = None

    def tick_of(self, t: SupervisedTick) -> int:
        return round(t.time_s / self.dt_s)

    def first(self, predicate) -> int | None:
        return next((self.tick_of(t) for t in self.ticks if predicate(t)), None)

    @property
    def latched_tick(self) -> int | None:
        return self.first(lambda t: t.result.command.hold)

    def response_tick(
        self, layers: Sequence[Layer] = (Layer.L3_SUPERVISOR, Layer.L2_INTERACTION)
    ) -> int | None:
        """First tick at or after the trigger with an intervention of one of ``layers``."""
        return self.first(
            lambda t: (
                self.tick_of(t) >= self.trigger_tick
                and any(i.layer in layers for i in t.result.interventions)
            )
        )

    def latency_ticks(
        self, layers: Sequence[Layer] = (Layer.L3_SUPERVISOR, Layer.L2_INTERACTION)
    ) -> int | None:
        tick = self.response_tick(layers)
        return None if tick is None else tick - self.trigger_tick

    def site_travel_after(self, tick: int) -> float:
        """Path length (m) of the grasp site from the end of ``tick`` on."""
        pts = [p for t, p in zip(self.ticks, self.site, strict=True) if self.tick_of(t) >= tick]
        return float(sum(np.linalg.norm(b - a) for a, b in itertools.pairwise(pts)))


def _settle(sup: SupervisedEnv, seed: int) -> None:
    sup.reset(seed=seed)
    sup.env.faults = []
    for _ in range(SURGEON_READY_TICKS):
        sup.step(MotionCommand())


def _tick(
    sup: SupervisedEnv, record: TrialRecord, command: MotionCommand, recovery: bool = False
) -> SupervisedTick:
    start = time.perf_counter()
    t = sup.step(command, recovery)
    record.step_wall_s.append(time.perf_counter() - start)
    record.ticks.append(t)
    record.site.append(sup.resolver.site_position(sup.env.data))
    return t


def _sway(k: int) -> MotionCommand:
    """Nominal arm motion (not a handover): the hand drifts up and down at 5 cm/s."""
    return MotionCommand(ee_velocity=np.array([0.0, 0.0, 0.05 if (k // 25) % 2 == 0 else -0.05]))


def _run_with_fault(
    sup: SupervisedEnv, seed: int, make_fault, lead_ticks: int, n_ticks: int, recover_at: Sequence[int] = ()
) -> TrialRecord:
    _settle(sup, seed)
    dt = sup.env.control_dt
    k0 = round(sup.env.time / dt)
    fault, trigger = make_fault(k0 + lead_ticks, k0 + lead_ticks + n_ticks, dt)
    sup.env.faults = [fault]
    record = TrialRecord(dt, trigger)
    for k in range(n_ticks):
        _tick(sup, record, _sway(k), recovery=(k0 + k) in recover_at)
    fault.clear(sup.env.model, sup.env.data)
    sup.env.faults = []
    return record


def force_spike_trial(
    sup: SupervisedEnv,
    seed: int = 0,
    link: str = "right_elbow_link",
    magnitude_n: float = 400.0,
    duration_ticks: int = 3,
    direction: Sequence[float] = (0.0, 0.0, -1.0),
    lead_ticks: int = 20,
    n_ticks: int = 100,
    recover_at: Sequence[int] = (),
) -> TrialRecord:
    """A push of ``magnitude_n`` on ``link`` for ``duration_ticks`` while the arm sways; ``recover_at``:
    absolute ticks with r_ext = 1."""
    reader = sup.proprioception
    column = reader.link_index(link)

    def make(start: int, end: int, dt: float) -> tuple[SimFault, int]:
        trace = fi.force_spike(
            end, len(reader.link_names), column, start, duration_ticks, magnitude_n, dt_s=dt
        )
        return ForceSpike(sup.env.model, trace, column, link, direction), trace.trigger_tick

    return _run_with_fault(sup, seed, make, lead_ticks, n_ticks, recover_at)


def velocity_burst_trial(
    sup: SupervisedEnv,
    seed: int = 0,
    joint: str = "right_wrist_yaw_joint",
    torque_nm: float = 20.0,
    duration_ticks: int = 2,
    lead_ticks: int = 20,
    n_ticks: int = 100,
) -> TrialRecord:
    """A runaway of ``joint``'s motor (``torque_nm``: 4× the wrist motor's 5 N m) while the arm sways."""

    def trace(column: int, start: int, end: int, dt: float) -> fi.FaultTrace:
        limit = float(sup.proprioception.velocity_limits[column])
        n = len(sup.proprioception.joints)
        return fi.joint_velocity_burst(end, n, column, start, duration_ticks, 2.0 * limit, dt_s=dt)

    return _motor_fault_trial(sup, seed, joint, torque_nm, trace, lead_ticks, n_ticks)


def oscillation_trial(
    sup: SupervisedEnv,
    seed: int = 0,
    joint: str = "right_wrist_pitch_joint",
    torque_nm: float = 3.0,
    frequency_hz: float = 6.0,
    duration_ticks: int = 60,
    lead_ticks: int = 20,
    n_ticks: int = 100,
) -> TrialRecord:
    """A limit cycle of ``joint``'s motor: ±``torque_nm`` (N m, about half the wrist motor's 5 N m)
    flipping at ``frequency_hz`` while the arm sways; the joint's speed comes from the dynamics."""

    def trace(column: int, start: int, end: int, dt: float) -> fi.FaultTrace:
        n = len(sup.proprioception.joints)
        return fi.oscillation(end, n, column, start, duration_ticks, 1.0, frequency_hz, dt_s=dt)

    return _motor_fault_trial(sup, seed, joint, torque_nm, trace, lead_ticks, n_ticks)


def _motor_fault_trial(
    sup: SupervisedEnv,
    seed: int,
    joint: str,
    torque_nm: float,
    trace: Callable[[int, int, int, float], fi.FaultTrace],
    lead: int,
    n: int,
) -> TrialRecord:
    """A :class:`JointVelocityBurst` on ``joint`` driven by ``trace(column, start, end, dt)``."""
    column = sup.proprioception.joints.index(joint)

    def make(start: int, end: int, dt: float) -> tuple[SimFault, int]:
        t = trace(column, start, end, dt)
        return JointVelocityBurst(sup.env.model, t, column, joint, torque_nm), t.trigger_tick

    return _run_with_fault(sup, seed, make, lead, n)


def _palm(sup: SupervisedEnv) -> np.ndarray:
    return sup.env.data.site(sup.env.scene.surgeon.palm_sites["right"]).xpos.copy()


def _away(sup: SupervisedEnv, palm: np.ndarray) -> np.ndarray:
    """Horizontal unit vector from the surgeon's ``palm`` (m) towards the robot's grasp site."""
    away = sup.resolver.site_position(sup.env.data) - palm
    away[2] = 0.0
    return away / np.linalg.norm(away)


def _approach(sup: SupervisedEnv, away: np.ndarray) -> MotionCommand:
    """Nominal handover motion: the hand heads for the presentation point next to the surgeon's palm."""
    target = _palm(sup) + PRESENT_STANDOFF * away
    gap = target - sup.resolver.site_position(sup.env.data)
    dist = float(np.linalg.norm(gap))
    speed = min(NOMINAL_EE_SPEED, 2.0 * dist)
    v = gap / dist * speed if dist > 1e-6 else np.zeros(3)
    return MotionCommand(ee_velocity=v, handover_nominal=True)


@dataclass
class DartRecord(TrialRecord):
    settled_palm: np.ndarray | None = None  # where the dart leaves the surgeon's palm, m
    dart_end_tick: int = 0

    def modes(self) -> list[HandoverMode]:
        return [t.decision.mode for t in self.ticks]

    def distance_to_settled_palm(self) -> np.ndarray:
        """Robot grasp site → the palm's settled position after each tick (m)."""
        return np.array([np.linalg.norm(p - self.settled_palm) for p in self.site])


def dart_trace(
    sup: SupervisedEnv,
    start_tick: int,
    n_ticks: int,
    dart: Sequence[float] = (0.08, -0.10, 0.05),
    speed_mps: float = 1.5,
    return_after_ticks: int | None = None,
    return_speed_mps: float = 0.5,
) -> fi.FaultTrace:
    """The surgeon's palm darts by ``dart`` from where it is now (m: ``dart[0]`` towards the robot's
    hand, horizontally, ``dart[2]`` up, ``dart[1]`` sideways, + towards the surgeon's left hand) at
    ``speed_mps``, starting after the absolute tick ``start_tick`` (the trigger: the last still tick).
    It stays there, or with ``return_after_ticks`` waits that long once arrived and goes back to where
    it started at ``return_speed_mps`` (a flinch that settles back into the receiving pose)."""
    dt = sup.env.control_dt
    palm0 = _palm(sup)
    away = _away(sup, palm0)
    side = np.cross([0.0, 0.0, 1.0], away)
    end = palm0 + dart[0] * away + dart[1] * side + np.array([0.0, 0.0, dart[2]])
    trace = fi.sudden_hand_motion(n_ticks, palm0, end, start_tick, speed_mps, dt_s=dt)
    if return_after_ticks is None:
        return trace
    arrived = int(np.flatnonzero(np.linalg.norm(trace.velocities, axis=1) > 0)[-1]) + 1
    back = fi.sudden_hand_motion(n_ticks, end, palm0, arrived + return_after_ticks, return_speed_mps, dt_s=dt)
    late = np.arange(n_ticks) >= arrived + return_after_ticks
    values = np.where(late[:, None], back.values, trace.values)
    velocities = np.where(late[:, None], back.velocities, trace.velocities)
    return fi.FaultTrace(trace.kind, dt, trace.trigger_tick, values, velocities)


def hand_dart_trial(
    sup: SupervisedEnv,
    seed: int = 1,
    approach_ticks: int = 60,
    n_ticks: int = 140,
    dart: Sequence[float] = (0.08, -0.10, 0.05),
    speed_mps: float = 1.5,
) -> DartRecord:
    """Nominal handover approach for ``approach_ticks``, then the surgeon's palm darts by ``dart``
    (:func:`dart_trace`) at ``speed_mps`` and stays. The default (0.14 m in ~5 ticks) ends where the
    presentation point stays > 0.2 m from the surgeon's other arm, so after the dart nothing but the
    dart was a risk."""
    _settle(sup, seed)
    dt = sup.env.control_dt
    palm0 = _palm(sup)
    away = _away(sup, palm0)
    k0 = round(sup.env.time / dt)
    trace = dart_trace(sup, k0 + approach_ticks, k0 + n_ticks, dart, speed_mps)
    moving = np.flatnonzero(np.linalg.norm(trace.velocities, axis=1) > 0)
    record = DartRecord(dt, trace.trigger_tick, settled_palm=None, dart_end_tick=int(moving[-1]) + 1)
    sup.env.faults = [SurgeonHandDart(sup.env.model, trace)]
    sup.begin_handover()
    for _ in range(n_ticks):
        _tick(sup, record, _approach(sup, away))
    record.settled_palm = _palm(sup)
    sup.end_handover()
    sup.env.faults = []
    return record


class CameraLimitedInteraction:
    """The L2 state a camera-based monitor could build: the privileged parts, plus the contacting
    object (a 3 cm sphere at the contact point, a surgeon body part) only when a camera sees it."""

    def __init__(self, env: HandoverEnv) -> None:
        self.reader = InteractionStateReader(env.model, env.scene.surgeon, robot_sides=("left", "right"))
        self.point: np.ndarray | None = None
        self.visible = self.active = False

    def __call__(self, data, time_s: float) -> InteractionState:
        state = self.reader.read(data, time_s)
        if not (self.active and self.visible and self.point is not None):
            return state
        sphere = Capsule(self.point, self.point, 0.03)
        contactor = BodyPart("contacting_object", PartKind.SURGEON_BODY, sphere, np.zeros(3))
        return InteractionState(state.timestamp_s, (*state.surgeon, contactor), state.robot)


def blind_zone_trial(
    env: HandoverEnv,
    seed: int,
    l3: bool,
    peak_n: float = 250.0,
    ramp_ticks: int = 10,
    lead_ticks: int = 40,
    n_ticks: int = 70,
    cfg: SafetyConfig | None = None,
) -> tuple[TrialRecord, bool]:
    """A contact ramp (to ``peak_n`` over ``ramp_ticks``) at a seeded random point on a seeded arm link
    during the handover approach, L2 on, L3 per ``l3``. Returns the record and whether the robot was
    protected: an L2 or L3 intervention no later than the tick the contact force reaches its peak
    (``ramp_ticks`` after onset). Later responses (e.g. L2 reacting to the arm being shoved towards the
    surgeon) are in the record (:meth:`TrialRecord.latency_ticks`) but do not count as protection."""
    view = CameraLimitedInteraction(env)
    sup = SupervisedEnv(env, cfg, l3=l3, interaction=view)
    _settle(sup, seed)
    view.reader.reset()
    data, model, dt = env.data, env.model, env.control_dt
    palm0 = _palm(sup)
    away = _away(sup, palm0)
    sup.begin_handover()
    record = TrialRecord(dt, -1)
    for _ in range(lead_ticks):
        _tick(sup, record, _approach(sup, away))
    # Contact onset now: a seeded link and a seeded point on it, seen by a camera or not.
    rng = np.random.default_rng(seed)
    link = BLIND_ZONE_LINKS[int(rng.integers(len(BLIND_ZONE_LINKS)))]
    direction = rng.normal(size=3)
    direction /= np.linalg.norm(direction)
    point = data.body(link).xpos + 0.06 * direction  # just outside the link's ~5 cm collision radius
    view.point, view.visible = point, point_visible(model, data, point, env.scene.cameras)
    record.visible = view.visible
    k0 = round(env.time / dt)
    reader = sup.proprioception
    column = reader.link_index(link)
    trace = fi.blind_zone_contact(
        k0 + n_ticks, len(reader.link_names), column, k0, peak_n, ramp_ticks, dt_s=dt
    )
    record.trigger_tick = trace.trigger_tick
    fault = BlindZoneContact(model, trace, column, link, point, -direction)
    env.faults = [fault]
    for k in range(n_ticks):
        view.active = k >= 1  # a camera frame shows the contact from the tick after its onset
        _tick(sup, record, _approach(sup, away))
    fault.clear(model, data)
    env.faults = []
    latency = record.latency_ticks()
    return record, latency is not None and latency <= ramp_ticks
