"""L3 on every tick, L2 during every handover and L1 on every base command, on either base of the
workflow env, through one arbiter (L3 > L2 > L1).

- Walking base: :class:`~roboassist_vla.runtime.supervised_whole_body.SupervisedWholeBody` becomes the
  env's ``body_step``: each 50 Hz tick reads proprioception, steps the L3 supervisor and arbitrates
  the command (L1's α(d) on the base velocity, the damped hold when latched) before the locomotion
  policy runs. The env's controller has no ``regulate`` hook of its own, so α applies once.
- Kinematic base (tests): the same supervisor and arbiter once per control period on the env action
  (:meth:`BodySupervision.filter`): the base velocity is regulated, a latch holds the arms at the
  posture captured at the latching tick with the base still.

L2 (:mod:`.handover_l2`, the configured interaction monitor) judges every tick on which
``handover_active()`` holds; otherwise nothing is flagged as handover motion.

A latch stays until :meth:`BodySupervision.reset` (the operator's explicit recovery); the reset
takes effect on the first tick with no anomaly present.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np

from roboassist_vla.control import WholeBodyCommand
from roboassist_vla.envs.layout import hand_actuator_names
from roboassist_vla.envs.workflow import WorkflowEnv
from roboassist_vla.runtime.handover_l2 import HandoverL2
from roboassist_vla.runtime.proprioception import G1_MONITORED_LINKS, ProprioceptionReader
from roboassist_vla.runtime.skills.context import arm_action_index
from roboassist_vla.runtime.supervised_whole_body import SupervisedWholeBody
from roboassist_vla.safety.arbiter import ArbiterResult, InterventionLog, SafetyArbiter
from roboassist_vla.safety.command import BaseVelocity, MotionCommand
from roboassist_vla.safety.config import SafetyConfig
from roboassist_vla.safety.navigation_regulator import NavigationRegulator
from roboassist_vla.safety.runtime_supervisor import RuntimeSupervisor, SupervisorStatus
from roboassist_vla.sim.robot import G1_BODY_JOINTS, RIGHT_ARM_JOINTS


@dataclass
class SafetySample:
    """The last tick's safety state, for logging: d (m), α, the latch and its reason."""

    clearance_m: float = float("inf")
    alpha: float = 1.0
    latched: bool = False
    reason: str = ""


class BodySupervision:
    """See the module docstring. ``l3=False`` keeps the detectors' flags but never latches; ``l2``
    (None: no interaction monitor) judges the handovers."""

    def __init__(
        self, env: WorkflowEnv, cfg: SafetyConfig | None = None, l3: bool = True, l2: HandoverL2 | None = None
    ) -> None:
        self.env = env
        self.cfg = cfg or SafetyConfig()
        self.l2 = l2
        self.handover_active: Callable[[], bool] = lambda: False
        self.l1 = NavigationRegulator.from_config(self.cfg.navigation)
        self.sample = SafetySample()
        self.latches: list[tuple[float, str]] = []  # (time s, reason) each time the latch engaged
        self._recovery = False
        self.walking: SupervisedWholeBody | None = None
        if env.base == "walking":
            self.walking = SupervisedWholeBody(env.controller, lambda: env.omega, self.cfg, l3)  # type: ignore[arg-type]
            self.walking.l2 = l2
            self.walking.l2_active = lambda: self.handover_active()
            env.body_step = self._tick
            self.supervisor, self.log = self.walking.supervisor, self.walking.log
        else:
            self.proprioception = ProprioceptionReader(env.model, G1_BODY_JOINTS, G1_MONITORED_LINKS)
            self.supervisor = RuntimeSupervisor(self.cfg.supervisor, self.proprioception.velocity_limits,
                                                self.proprioception.link_regions)  # fmt: skip
            self.log = InterventionLog()
            self.arbiter = SafetyArbiter(self.l1, self.log)
            self.l3 = l3
            arm = env.layout.arm_joints()
            self._arm_in_body = np.array([G1_BODY_JOINTS.index(j) for j in arm])
            # Where the entries sit in the env's action, by name (layout order: left, then right).
            self._arms = arm_action_index(env)
            self._hands = env.layout.action_index(env.layout.hand_actuators())
            self._right_arm = env.layout.action_index(RIGHT_ARM_JOINTS)
            self._right_hand = env.layout.action_index(hand_actuator_names("right"))
            self._hand_ids = {a: env.model.actuator(a).id for a in env.layout.hand_actuators()}

    @property
    def latched(self) -> bool:
        return bool(self.supervisor.latched)

    def reset(self) -> None:
        """The operator's explicit recovery request (cleared once the latch releases)."""
        self._recovery = True

    def _note(self, status: SupervisorStatus, result: ArbiterResult, clearance: float) -> None:
        was = self.sample.latched
        self.sample = SafetySample(clearance, self.l1.regulate(BaseVelocity(), clearance).alpha,
                                   bool(status.latched), status.reason or "")  # fmt: skip
        if status.latched and not was:
            self.latches.append((float(self.env.time), status.reason or ""))
        if self._recovery and not status.latched:
            self._recovery = False
        del result

    def _tick(self, data: mujoco.MjData, command: WholeBodyCommand) -> None:
        assert self.walking is not None
        tick = self.walking.step(data, command, recovery=self._recovery)
        pelvis = data.body("pelvis").xpos
        self._note(tick.status, tick.result, float(self.env.omega.clearance(pelvis[:2])))

    def filter(self, action: np.ndarray) -> np.ndarray:
        """The action to send this control period (kinematic base; the walking base is supervised
        inside the env's ticks and passes it on unchanged)."""
        if self.walking is not None:
            return action
        env = self.env
        status = self.supervisor.step(self.proprioception.read(env.data, env.time), self._recovery)
        if not self.l3:
            status = status.bypassed()
        v = action[-3:]
        arms = np.asarray(action)[self._arms]
        decision = None if self.l2 is None else self.l2.decide(env.data, env.time, self.handover_active())
        command = MotionCommand(base=BaseVelocity(*(float(x) for x in v)), arm_targets=arms,
                                handover_nominal=decision is not None)  # fmt: skip
        clearance = float(env.omega.clearance(env.data.body("pelvis").xpos[:2]))
        result = self.arbiter.arbitrate(env.time, command, status, decision, clearance)
        self._note(status, result, clearance)
        out = np.array(action, dtype=np.float64, copy=True)
        if result.command.hold:
            hold = self.supervisor.hold_posture
            assert hold is not None, "latched without a hold posture"
            out[self._arms] = hold[self._arm_in_body]
            out[self._hands] = self._servo_targets(env.layout.hand_actuators())
            out[-3:] = 0.0
            return out
        if decision is not None and not decision.allows_nominal:
            assert self.l2 is not None
            out[self._right_arm] = self.l2.arm_targets(env.data, result.command.ee_velocity, env.control_dt)
            out[self._right_hand] = self._servo_targets(hand_actuator_names("right"))  # servos keep theirs
        b = result.command.base
        out[-3:] = (b.vx, b.vy, b.yaw_rate)
        return out

    def _servo_targets(self, actuators: tuple[str, ...]) -> list[float]:
        """The hand servos' current position targets (``data.ctrl``, rad), in ``actuators`` order."""
        return [float(self.env.data.ctrl[self._hand_ids[a]]) for a in actuators]
