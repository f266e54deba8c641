"""``grasp_<object>``, ``place`` and ``handover``: an expert policy driving the arms at a work station.

Phases, each a few control periods:

1. ``station``: step the base from where navigation left it to the work station of the per-skill env
   (:mod:`roboassist_vla.runtime.work_stations`: for a grasp, the station in front of the object's
   place in the instrument row, as the per-skill grasp task's station is in front of its spawn
   region, slid along the table edge to the object as it lies), arms at the hold targets;
2. ``settle``: base velocity zero until the gait has come to rest; the base steps back to the
   station (at most :data:`RESTATIONS` times) if the gait's coming to rest carried it out of the
   accepted distance;
3. ``act``: the policy of the configured source (:mod:`roboassist_vla.runtime.skill_sources`) runs
   on an :class:`~roboassist_vla.runtime.expert_view.ExpertView`, base velocity zero, until it is
   ``done`` or its time limit passes. A policy that raises, returns a non-finite or mis-shaped action,
   or takes longer than ``limits.act_call_s`` of wall time for one call fails the skill; the executor
   then holds the robot where it is;
4. ``verify``: a short wait (a released object comes to rest), then the effect is checked on the
   simulation: a grasp holds the object (hand contacts and nothing else, lifted
   :data:`~roboassist_vla.envs.predicates.LIFT_HEIGHT` above where it lay); a place or a handover
   delivered it by the env's own predicate (``env.deliveries``, the one that scores the run);
5. ``leave`` (a handover that delivered): the base steps back out to the handover staging pose
   (facing the surgeon), out of the zone where L1 slows it most (turning to leave from the station,
   the gait walked the base into Ω_op, where L1 stops it), the empty arms back to the ready pose
   (held out toward the surgeon they kept the base stepping to rebalance);
6. ``stow`` (a one-hand grasp that holds): the carry posture of :mod:`.carry` (object in close to
   the torso, firmer squeeze), base still, then the hold is checked again; the skill succeeds holding
   the object in that posture, which the executor keeps while the base walks.
"""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Callable, Mapping
from typing import Any

import mink
import numpy as np

from roboassist_vla.control import BaseState, Pose2D
from roboassist_vla.envs.predicates import LIFT_HEIGHT, GraspCheck, grasp_check
from roboassist_vla.planner.robot_task import ParamValue
from roboassist_vla.runtime.base_motion import (
    HANDOVER_STATION,
    LEAVE_STATION,
    WALKING_WORK_STATION,
    WORK_STATION,
    BaseDrive,
    base_state,
    stance_state,
    with_base,
)
from roboassist_vla.runtime.expert_view import ExpertView
from roboassist_vla.runtime.joint_slew import JointSlewLimit
from roboassist_vla.runtime.skill import Skill, SkillTick
from roboassist_vla.runtime.skill_sources import EXPERT_HANDS, ExpertPolicy, make_policy
from roboassist_vla.runtime.skills.carry import CarryStow
from roboassist_vla.runtime.skills.context import SkillContext, arm_action_index, ready_action
from roboassist_vla.runtime.work_stations import (
    grasp_station,
    handover_staging,
    handover_station,
    place_station,
)
from roboassist_vla.safety.clearance import OrientedBox
from roboassist_vla.sim.scene.objects import object_class
from roboassist_vla.sim.scene.tables import HANDOVER_TABLE, STERILE_TABLE

# At the station's time limit, a base this close (m) to its station starts the arm skill anyway: the
# experts aim in the world frame, and the walking base hunting about a 2 cm goal (each corrective step
# moves it 3-5 cm) had ended 10 of 22 failed station steps 2-5 cm off (bench/deploy.py --n=10). The
# handover's expert aims at the surgeon's live palm from wherever the base stands; its step in is
# slowed by L1 near the surgeon, and 7 of 7 failed handover stations stood 6-12 cm short.
STATION_ACCEPT_M = {"grasp": 0.05, "place": 0.05, "handover": 0.13}
# The gauze's edge rake slides the gauze over the table edge and needs its 2 cm station: accepted
# within 5 cm, its grasps failed 7 of 7 times with the base 2-5 cm off (bench/deploy.py --n=10).
GRASP_ACCEPT_M = {"gauze": 0.025}
# The walking base's handover station stands this much (m) farther from the zone than the per-skill
# task's: there, at the start of ``over``, the surgeon's offered palm is 0.44 m ahead of the pelvis; from
# the walking base's station it was 0.40-0.41 m ahead and ~4 cm higher (the balancing pelvis stands
# 2.3 cm lower), and the robot's palm, moving in over it, struck the surgeon's curled fingers (30 N),
# which shoved the base 10-15 cm back and left the palm out of reach: 4 of 8 handovers stalled in
# ``over`` (bench/deploy.py --n=10; traced on seed 0, where 4 cm farther delivers).
WALKING_HANDOVER_BACK_M = 0.04
RESTATIONS = 2  # steps back to the station after settling out of it, per skill
# The settled check averages the base pose over this long (s, about one gait cycle): judged at one
# instant, the pelvis' 3-7 cm sway with each step sent the base back to a station it stood on (grasp
# seeds 1-3: 2 restations each, 15-20 s of a 25-38 s gauze grasp, the arm starting as far off anyway).
STANCE_WINDOW_S = 1.0
# After the station's time limit the base keeps stepping for up to this long (s) and the arm skill
# starts the first moment it is within the accepted distance: the walking base hunts about its
# station, passing through that distance every few seconds, and 10 of 28 skills had failed because
# it was 6-17 cm off at the one instant of the limit (bench/deploy.py --n=10).
STATION_GRACE_S = 6.0


class ManipulationSkill(Skill):
    """``kind`` is ``"grasp"`` (of ``obj``), ``"place"`` or ``"handover"`` (of ``params["object"]``)."""

    def __init__(
        self, ctx: SkillContext, hold: Callable[[], np.ndarray], kind: str, obj: str | None = None
    ) -> None:
        self.ctx = ctx
        self._hold = hold
        self.kind = kind
        self.name = f"grasp_{obj}" if kind == "grasp" else kind
        self.obj = obj or ""
        self.phase = "station"
        self.steps = 0
        self.policy: ExpertPolicy | None = None
        self.view: ExpertView | None = None
        self.area: OrientedBox | None = None
        self.place_table = HANDOVER_TABLE
        self.drive: BaseDrive | None = None
        self._rest_z = 0.0
        self._last = np.zeros(0)
        self._held = 0
        self._from = np.zeros(0)
        self._raw = np.zeros(0)
        self.stow: CarryStow | None = None
        self.slew: JointSlewLimit | None = None

    # ------------------------------------------------------------------------------- start
    def start(self, params: Mapping[str, ParamValue], obs: dict[str, Any], info: dict[str, Any]) -> None:
        if self.kind != "grasp":
            self.obj = str(params["object"])
        self.hand = str(params.get("hand", "right"))
        env, tables = self.ctx.env, self.ctx.tables()
        self.two_hand = object_class(self.obj).hands == 2
        if self.kind == "grasp":
            pose = info["object_poses"][self.obj]
            self._rest_z = float(pose[2]) - 0.001
            yaw = mink.SO3(np.asarray(pose[3:7], dtype=float)).compute_yaw_radians()
            station = grasp_station(tables[STERILE_TABLE], self.obj, self.ctx.row[self.obj], pose[:2], yaw)
        elif self.kind == "place":
            self.place_table, self.area = self.ctx.place_target(str(params["site"]), self.obj)
            station = place_station(self.area, tables[self.place_table])
        else:
            back = WALKING_HANDOVER_BACK_M if env.base == "walking" else 0.0
            station = handover_station(env.surgeon, back)
            # The surgeon sees the robot coming with the object and holds out a hand while the base
            # steps in: the expert then moves in at once (from the arm's start the offer took ~2.6 s
            # of the handover, the surgeon's turn and reach plus the 0.2 s a still palm needs).
            if self.ctx.on_handover is not None:
                self.ctx.on_handover(self.obj)
        self.station = station
        # Whatever the hand held is let go of (place, handover) or not yet held (a new grasp) from here.
        self.ctx.carrying = None
        self.drive = self._new_station_drive()
        self.phase, self.steps = "station", 0
        self._restations = 0
        # The last gait cycle's base poses (~1 s): the settled check judges where the base stands.
        self._stance: deque[BaseState] = deque(maxlen=self.ctx.steps(STANCE_WINDOW_S))

    # -------------------------------------------------------------------------------- tick
    def tick(self, obs: dict[str, Any], info: dict[str, Any]) -> SkillTick:
        self.steps += 1
        limits = self.ctx.limits
        if self.phase in ("station", "settle"):
            self._stance.append(base_state(self.ctx.env))
        if self.phase == "station":
            return self._station()
        if self.phase == "settle":
            # A grasp starts from the per-skill task's start: arms ready, hands open (the expert's IK
            # steps from the arm's posture; after a failed try that posture is anywhere).
            hold = self._hold() if self.kind != "grasp" else self._toward_ready(self.steps)
            if self.steps >= self.ctx.steps(limits.settle_s):
                self._after_settle()
            self._last = self._still(hold)
            return SkillTick.running(self._last)
        if self.phase == "act":
            return self._act(obs, info)
        if self.phase == "stow":
            return self._stow(obs, info)
        if self.phase == "leave":
            return self._leave()
        if self.steps >= self.ctx.steps(limits.verify_s):
            return self._verify()
        assert self.view is not None
        return SkillTick.running(self._still(self._last))

    def _toward_ready(self, step: int) -> np.ndarray:
        """The hold action blended toward the ready action, all the way after ``settle_s``."""
        u = min(1.0, step / self.ctx.steps(self.ctx.limits.settle_s))
        if step <= 1:
            self._from = np.array(self._hold(), dtype=np.float64, copy=True)
        return (1.0 - u) * self._from + u * ready_action(self.ctx.env)

    def _enter(self, phase: str) -> None:
        self.phase, self.steps = phase, 0

    @staticmethod
    def _still(action: np.ndarray) -> np.ndarray:
        out = np.array(action, dtype=np.float64, copy=True)
        out[-3:] = 0.0
        return out

    def _station(self) -> SkillTick:
        env, drive = self.ctx.env, self.drive
        assert drive is not None
        accept = self._accept_m()
        if drive.arrived or (drive.timed_out(env.time) and drive.within_tolerance(env, accept)):
            self._enter("settle")
            return SkillTick.running(self._still(self._hold()))
        if drive.timed_out(env.time - STATION_GRACE_S):
            distance, heading = drive.errors(env)
            return SkillTick.failed(f"work station not reached: {distance:.3f} m, {heading:.3f} rad off")
        return SkillTick.running(with_base(self._hold(), drive.command(env)))

    def _accept_m(self) -> float:
        """How far (m) from its station the base may stand for the arm skill to start."""
        accept = STATION_ACCEPT_M[self.kind]
        return GRASP_ACCEPT_M.get(self.obj, accept) if self.kind == "grasp" else accept

    def _after_settle(self) -> None:
        """Start the arm skill, or step back to the station if the gait's last steps as it came to
        rest carried the base out of the accepted distance (traced: 6 cm sideways within the 0.5 s of
        settling, after a station reached within 1 cm; the expert then never had its object where its
        task had put it)."""
        drive = self.drive
        assert drive is not None
        settled = drive.within_tolerance(self.ctx.env, self._accept_m(), stance_state(self._stance))
        if settled or self._restations >= RESTATIONS:
            self._enter("act")
            return
        self._restations += 1
        self.drive = self._new_station_drive()
        self._enter("station")

    def _new_station_drive(self) -> BaseDrive:
        """A fresh drive to this skill's work station, with the tolerances and time limit of its kind."""
        cfg = WALKING_WORK_STATION if self.ctx.env.base == "walking" else WORK_STATION
        limit = self.ctx.limits.station_s
        if self.kind == "handover":
            cfg, limit = HANDOVER_STATION, self.ctx.limits.handover_station_s
        station = self.station
        return BaseDrive(Pose2D(station.x, station.y, station.yaw), [], cfg, limit)

    def _act(self, obs: dict[str, Any], info: dict[str, Any]) -> SkillTick:
        ctx = self.ctx
        try:
            if self.policy is None:
                if self.hand not in EXPERT_HANDS and not self.two_hand:
                    return SkillTick.failed(
                        f"{self.kind} with the {self.hand} hand: the experts use {EXPERT_HANDS}"
                    )
                self.view = ExpertView(ctx.env, self.obj, self.area)
                if self.kind != "grasp":
                    self.view.hold_hand(self._hold())
                self.slew = JointSlewLimit(arm_action_index(ctx.env), ctx.env.control_dt)
                self.slew.start(self._last)
                self.policy = make_policy(ctx.source, self.kind, self.obj, self.view)
                self.policy.reset(ctx.next_seed())
            assert self.view is not None
            started = time.perf_counter()
            raw = self.policy.act(self.view.observation(obs), info)
            elapsed = time.perf_counter() - started
        except Exception as err:  # a policy that raises fails its skill; the run goes on
            return SkillTick.failed(f"policy raised {type(err).__name__}: {err}")
        action = np.asarray(raw, dtype=np.float64).reshape(-1)
        if action.shape != (self.view.layout.action_dim,):
            return SkillTick.failed(
                f"policy action of shape {action.shape}, expected {self.view.layout.action_dim}"
            )
        if not np.all(np.isfinite(action)):
            return SkillTick.failed("policy returned a non-finite action")
        if elapsed > ctx.limits.act_call_s:
            return SkillTick.failed(f"policy call took {elapsed:.2f} s (limit {ctx.limits.act_call_s} s)")
        self._raw = action
        assert self.slew is not None
        self._last = self.slew(self.view.full_action(action, self._hold()))
        if self.policy.done or self._held_long_enough():
            self._enter("verify")
        elif self.steps >= ctx.steps(ctx.limits.act_s):
            phase = getattr(self.policy, "phase", "?")
            detail = f"{self.name} did not finish in {ctx.limits.act_s:.0f} s (phase {phase}"
            if self.kind == "grasp":
                c = self._grasp_check()
                detail += (
                    f"; lift {c.lift:.3f} m, hand contact {c.touches_hand}, other contacts {c.other_contacts}"
                )
            return SkillTick.failed(detail + ")")
        return SkillTick.running(self._last)

    def _verify_returned(self) -> SkillTick:
        """A place back on the sterile table: no delivery to count, so the effect is the per-skill
        place task's predicate on that table and the object's own spot."""
        assert self.area is not None
        check = self.ctx.env.place_check(self.obj, STERILE_TABLE, self.area)
        if check.success:
            return SkillTick.succeeded(f"{self.obj} back on the sterile table")
        return SkillTick.failed(
            f"{self.obj} not back on the sterile table: in its spot {check.in_area}, on the table "
            f"{check.on_table}, at rest {check.at_rest}, released {check.released}"
        )

    def _leave(self) -> SkillTick:
        """Back to the staging pose after a handover; a base that cannot get there within the limit
        leaves the delivery made (the effect holds) and navigation plans from where it stands."""
        env, drive = self.ctx.env, self.drive
        assert drive is not None
        if drive.arrived or drive.timed_out(env.time):
            return SkillTick.succeeded(f"{self.obj} delivered (handover)")
        return SkillTick.running(with_base(self._toward_ready(self.steps), drive.command(env)))

    def _stow(self, obs: dict[str, Any], info: dict[str, Any]) -> SkillTick:
        """The carry posture (:mod:`.carry`), then back to ``verify`` (the hold checked again)."""
        assert self.stow is not None and self.view is not None and self.slew is not None
        self._last = self.slew(self.view.full_action(self.stow.act(obs, info), self._hold()))
        if self.stow.arrived or self.steps >= self.ctx.steps(self.ctx.limits.stow_s):
            self._enter("verify")
        return SkillTick.running(self._last)

    def _grasp_check(self) -> GraspCheck:
        env = self.ctx.env
        body, geoms = env.object_ids(self.obj)
        sides = ("left", "right") if self.two_hand else ("right",)
        hands = np.concatenate([env.hand_geoms(s) for s in sides])
        return grasp_check(env.data, body, geoms, hands, self._rest_z)

    def _held_long_enough(self) -> bool:
        """A grasp ends once the object has been held and lifted for ``limits.verify_s`` (a grasp
        policy ends by holding, which has no end of its own)."""
        if self.kind != "grasp":
            return False
        self._held = self._held + 1 if self._grasp_check().success else 0
        return self._held >= self.ctx.steps(self.ctx.limits.verify_s)

    def _verify(self) -> SkillTick:
        env = self.ctx.env
        if self.kind == "grasp":
            check = self._grasp_check()
            if check.success and not self.two_hand and self.stow is None:
                assert self.view is not None
                self.stow = CarryStow(self.view, self._raw)
                self._enter("stow")
                return SkillTick.running(self._still(self._last))
            if check.success:
                self.ctx.carrying = self.obj
                posture = " in the carry posture" if self.stow is not None else ""
                return SkillTick.succeeded(f"holding the {self.obj} {check.lift:.3f} m up{posture}")
            return SkillTick.failed(
                f"not held: lift {check.lift:.3f} m (needs {LIFT_HEIGHT}), hand contact "
                f"{check.touches_hand}, other contacts {check.other_contacts}"
            )
        if self.kind == "place" and self.place_table == STERILE_TABLE:
            return self._verify_returned()
        mode = next((d.mode for d in env.deliveries if d.object == self.obj), None)
        if mode == self.kind == "handover" and self.phase != "leave":
            staging = handover_staging(env.surgeon)
            self.drive = BaseDrive(Pose2D(staging.x, staging.y, staging.yaw), [], LEAVE_STATION,
                                   self.ctx.limits.handover_station_s)  # fmt: skip
            self._enter("leave")
            return SkillTick.running(self._still(self._last))
        if mode == self.kind:
            return SkillTick.succeeded(f"{self.obj} delivered ({mode})")
        return SkillTick.failed(f"{self.obj} not delivered by the env's predicate (found: {mode})")
