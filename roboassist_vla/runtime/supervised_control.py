"""Every control tick of a manipulation env passes L3 and the :class:`~roboassist_vla.safety.SafetyArbiter`.

:class:`SupervisedEnv` wraps a :class:`~roboassist_vla.envs.base.RoboAssistEnv` (fixed-base skill
tasks: grasp, place, handover) so that the only way a :class:`~roboassist_vla.safety.MotionCommand`
reaches ``data.ctrl`` is, each tick:

1. read :class:`~roboassist_vla.safety.Proprioception` from the state the last tick left
   (:mod:`.proprioception`) and step the :class:`~roboassist_vla.safety.RuntimeSupervisor`
   (r_t^ext = the ``recovery`` argument);
2. while a handover runs (:meth:`SupervisedEnv.begin_handover`), judge the privileged interaction
   state with the L2 monitor (geometric by default, :mod:`.interaction_state`) and step the
   :class:`~roboassist_vla.safety.HandoverRegulator` (its avoidance direction from the closest pair);
3. arbitrate L3 > L2 > L1 (``clearance_m`` of the pelvis to Ω_op for L1; the base is fixed here, so
   L1 only ever sees a zero base command);
4. turn the arbitrated command into the env action — ``hold`` (L3 latched): every body joint's PD
   target := the hold posture the supervisor captured at the latching tick (the damped hold: PD with
   damping about a fixed posture, zero base velocity), hand servos kept where they are; ``ee_velocity``:
   resolved rate (:mod:`.ee_velocity`); ``arm_targets``/``hand_targets`` as given; no arm command:
   hold the arm posture measured when it stopped being commanded; no hand command: servos keep theirs;
5. ``env.step`` (physics; a :class:`~.sim_faults.FaultHookMixin` env injects its faults here).

Latching terminates the current skill (``terminate_skill`` on that tick;
:attr:`SupervisedEnv.skill_terminated` stays set until :meth:`SupervisedEnv.start_skill`) and every
later motion command is rejected and replaced by the hold until a tick with ``recovery=True`` on
which no anomaly is present.

``l2`` / ``l3`` = False switch a layer off for ablations: L3 off still runs the detectors (their
flags are reported) but hands the arbiter an unlatched status; L2 off hands it a NOMINAL decision.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

import mujoco
import numpy as np

from roboassist_vla.envs.base import RoboAssistEnv
from roboassist_vla.runtime.ee_velocity import EEVelocityResolver
from roboassist_vla.runtime.interaction_state import InteractionStateReader
from roboassist_vla.runtime.proprioception import G1_MONITORED_LINKS, ProprioceptionReader
from roboassist_vla.safety.arbiter import ArbiterResult, InterventionLog, SafetyArbiter
from roboassist_vla.safety.command import MotionCommand
from roboassist_vla.safety.config import SafetyConfig
from roboassist_vla.safety.handover_regulator import HandoverDecision, HandoverMode, HandoverRegulator
from roboassist_vla.safety.interaction_monitor import Assessment, InteractionMonitor, InteractionState
from roboassist_vla.safety.monitors.geometric import GeometricMonitor, Proximity, closest_approach
from roboassist_vla.safety.navigation_regulator import NavigationRegulator
from roboassist_vla.safety.runtime_supervisor import RuntimeSupervisor, SupervisorStatus
from roboassist_vla.sim.robot import G1_BODY_JOINTS


@dataclass(frozen=True, eq=False)
class SupervisedTick:
    """What one supervised tick saw and did (``status`` is the supervisor's own, even with L3 off)."""

    time_s: float
    status: SupervisorStatus
    assessment: Assessment | None
    proximity: Proximity | None
    decision: HandoverDecision | None
    result: ArbiterResult
    observation: Any
    info: dict[str, Any]


class SupervisedEnv:
    """See the module docstring. ``interaction`` overrides how the L2 state is read (e.g. camera-limited)."""

    def __init__(
        self,
        env: RoboAssistEnv,
        cfg: SafetyConfig | None = None,
        l2: bool = True,
        l3: bool = True,
        monitor: InteractionMonitor | None = None,
        interaction: Callable[[mujoco.MjData, float], InteractionState] | None = None,
    ) -> None:
        self.env = env
        self.cfg = cfg or SafetyConfig()
        self.l2, self.l3 = l2, l3
        model = env.model
        self.proprioception = ProprioceptionReader(model, G1_BODY_JOINTS, G1_MONITORED_LINKS)
        self.supervisor = RuntimeSupervisor(
            self.cfg.supervisor, self.proprioception.velocity_limits, self.proprioception.link_regions
        )
        self.log = InterventionLog()
        self.arbiter = SafetyArbiter(NavigationRegulator.from_config(self.cfg.navigation), self.log)
        self.regulator = HandoverRegulator(self.cfg.handover)
        self.monitor = monitor or GeometricMonitor(self.cfg.geometric)
        side = env.layout.primary_side
        self.interaction_reader = InteractionStateReader(
            model, env.scene.surgeon, robot_sides=("left", "right")
        )
        self._interaction = interaction or self.interaction_reader.read
        self.resolver = EEVelocityResolver(model, env.layout.arm_joints(), f"{side}_hand_grasp_site")
        self._arm_qpos = np.array([model.jnt_qposadr[model.joint(j).id] for j in env.layout.arm_joints()])
        self._hand_act = np.array([model.actuator(a).id for a in env.layout.hand_actuators()])
        self._n_arm = len(self._arm_qpos)
        self.handover_active = False
        self.skill_terminated = False
        self._arm_hold: np.ndarray | None = None
        self.ticks = 0

    # ---------------------------------------------------------------------------- skill lifecycle
    def reset(self, seed: int | None = None) -> tuple[Any, dict[str, Any]]:
        """Reset the env and every layer (a fresh supervisor: a new episode starts unlatched)."""
        obs, info = self.env.reset(seed=seed)
        self.supervisor = RuntimeSupervisor(
            self.cfg.supervisor, self.proprioception.velocity_limits, self.proprioception.link_regions
        )
        self.regulator.reset()
        self.interaction_reader.reset()
        self.resolver.reset()
        self.handover_active = self.skill_terminated = False
        self._arm_hold = None
        self.ticks = 0
        return obs, info

    def begin_handover(self) -> None:
        """L2 starts judging; the regulator starts PAUSED and needs K fresh safe assessments."""
        self.regulator.reset()
        self.handover_active = True

    def end_handover(self) -> None:
        self.handover_active = False

    def start_skill(self) -> None:
        """A new skill begins (after a latch-terminated one and a recovery)."""
        self.skill_terminated = False

    # ---------------------------------------------------------------------------------- the tick
    def _status(self, recovery: bool) -> SupervisorStatus:
        # Stamped with the env's episode clock (env.time), shared with the surgeon script and the faults.
        status = self.supervisor.step(self.proprioception.read(self.env.data, self.env.time), recovery)
        if self.l3:
            return status
        return replace(status, latched=False, terminate_skill=False, reason="L3 off")

    def _l2(self, now: float) -> tuple[Assessment | None, Proximity | None, HandoverDecision | None]:
        if not self.handover_active:
            return None, None, None
        state = self._interaction(self.env.data, now)
        assessment = self.monitor.assess(None, state)
        proximity = closest_approach(state)
        if not self.l2:
            return assessment, proximity, HandoverDecision(now, HandoverMode.NOMINAL, None, 0, "L2 off")
        return assessment, proximity, self.regulator.step(now, assessment, proximity)

    def _action(self, command: MotionCommand) -> np.ndarray:
        env, data = self.env, self.env.data
        hand = data.ctrl[self._hand_act].copy()
        if command.hold:
            hold = self.supervisor.hold_posture
            assert hold is not None, "latched without a hold posture"
            env.pd.targets[:] = hold
            self.resolver.reset()
            return np.concatenate([hold[[env.pd.joint_index[j] for j in env.layout.arm_joints()]], hand])
        if command.arm_targets is not None:
            arm, self._arm_hold = np.asarray(command.arm_targets), None
            self.resolver.reset()
        elif command.ee_velocity is not None:
            arm, self._arm_hold = self.resolver.targets(data, command.ee_velocity, env.control_dt), None
        else:
            if self._arm_hold is None:
                self._arm_hold = data.qpos[self._arm_qpos].copy()
            arm = self._arm_hold
            self.resolver.reset()
        if command.hand_targets is not None:
            hand = np.asarray(command.hand_targets)
        return np.concatenate([arm, hand])

    def step(self, command: MotionCommand, recovery: bool = False) -> SupervisedTick:
        """One control tick: sensors → L3 → L2 → arbiter → action → physics."""
        now = float(self.env.time)
        status = self._status(recovery)
        assessment, proximity, decision = self._l2(now)
        clearance = float(self.env.omega.clearance(self.env.data.body("pelvis").xpos[:2]))
        result = self.arbiter.arbitrate(now, command, status, decision, clearance)
        if result.terminate_skill:
            self.skill_terminated = True
        action = self._action(result.command)
        obs, _, _, _, info = self.env.step(action)
        self.ticks += 1
        return SupervisedTick(now, status, assessment, proximity, decision, result, obs, info)
