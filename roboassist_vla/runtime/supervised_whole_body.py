"""L3 and the arbiter on the walking G1: each :class:`~roboassist_vla.control.WholeBodyCommand` is arbitrated.

:class:`SupervisedWholeBody` sits in front of a :class:`~roboassist_vla.control.WholeBodyController`
(floating base, RL locomotion). Each 50 Hz tick it reads proprioception (:mod:`.proprioception`),
steps the :class:`~roboassist_vla.safety.RuntimeSupervisor` and passes the command through the
:class:`~roboassist_vla.safety.SafetyArbiter` (L3 > L2 > L1), with the pelvis clearance d to Ω_op
for L1. With an :attr:`SupervisedWholeBody.l2` (:mod:`.handover_l2`), every tick on which
``l2_active()`` holds (a handover moves the arm) is judged by the interaction monitor and the command
is flagged as nominal handover motion: when the decision is not NOMINAL the arbiter replaces the arm
motion by the decision's end-effector velocity, resolved into the right arm's joint targets (the
other joints keep the command's, the hand servos theirs, the base stands). The arbiter's L1 replaces
the controller's ``regulate`` hook for commands sent through this class: build the controller
without :class:`~.navigation_safety.L1VelocityRegulator`, or α(d) is applied twice.

Latched ⇒ the damped hold of a standing humanoid: base velocity command zero (the locomotion policy
keeps balancing on the spot: legs cannot be frozen without falling), every waist/arm joint held by
the controller's PD at the posture captured at the latching tick, hands keep their last targets;
every motion command is rejected until an explicit recovery with no anomaly present.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from roboassist_vla.control import (
    STAND_STILL,
    TickReport,
    VelocityCommand,
    WholeBodyCommand,
    WholeBodyController,
)
from roboassist_vla.control.whole_body_controller import RIGHT_ARM_JOINTS, UPPER_BODY_JOINTS
from roboassist_vla.runtime.handover_l2 import HandoverL2
from roboassist_vla.runtime.proprioception import G1_MONITORED_LINKS, ProprioceptionReader
from roboassist_vla.runtime.sim_faults import SimFault
from roboassist_vla.safety.arbiter import ArbiterResult, InterventionLog, SafetyArbiter
from roboassist_vla.safety.clearance import ProtectedRegion
from roboassist_vla.safety.command import BaseVelocity, MotionCommand
from roboassist_vla.safety.config import SafetyConfig
from roboassist_vla.safety.navigation_regulator import NavigationRegulator
from roboassist_vla.safety.runtime_supervisor import RuntimeSupervisor, SupervisorStatus
from roboassist_vla.sim.robot import G1_BODY_JOINTS


@dataclass(frozen=True, eq=False)
class WholeBodyTick:
    status: SupervisorStatus
    result: ArbiterResult
    report: TickReport


class SupervisedWholeBody:
    """See the module docstring. ``faults`` run after arbitration, right before the tick's physics."""

    def __init__(
        self,
        controller: WholeBodyController,
        region: ProtectedRegion | Callable[[], ProtectedRegion],
        cfg: SafetyConfig | None = None,
        l3: bool = True,
    ) -> None:
        self.controller = controller
        self.cfg = cfg or SafetyConfig()
        self.l3 = l3
        self._region = region if callable(region) else (lambda: region)
        self.proprioception = ProprioceptionReader(controller.model, G1_BODY_JOINTS, G1_MONITORED_LINKS)
        # e^O watches the waist and arms: the legs' reversals are the policy's gait (see RuntimeSupervisor).
        upper = [i for i, j in enumerate(self.proprioception.joints) if j in UPPER_BODY_JOINTS]
        self.supervisor = RuntimeSupervisor(
            self.cfg.supervisor, self.proprioception.velocity_limits, self.proprioception.link_regions,
            oscillation_joints=upper,
        )  # fmt: skip
        self.log = InterventionLog()
        self.arbiter = SafetyArbiter(NavigationRegulator.from_config(self.cfg.navigation), self.log)
        self._upper = [G1_BODY_JOINTS.index(j) for j in UPPER_BODY_JOINTS]
        self.faults: Sequence[SimFault] = ()
        self.ticks = 0
        self.l2: HandoverL2 | None = None
        self.l2_active: Callable[[], bool] = lambda: False
        self._tick_s = controller.model.opt.timestep * controller.policy.decimation

    def step(self, data: mujoco.MjData, command: WholeBodyCommand, recovery: bool = False) -> WholeBodyTick:
        now = float(data.time)
        status = self.supervisor.step(self.proprioception.read(data, now), recovery)
        if not self.l3:
            status = status.bypassed()
        state = self.controller.base_state(data)
        v = command.base_velocity
        decision = None if self.l2 is None else self.l2.decide(data, now, self.l2_active())
        motion = MotionCommand(
            base=BaseVelocity(v.vx, v.vy, v.yaw_rate),
            arm_targets=np.fromiter(command.joint_targets.values(), float) if command.joint_targets else None,
            hand_targets=np.fromiter(command.hand_targets.values(), float) if command.hand_targets else None,
            handover_nominal=decision is not None,
        )
        result = self.arbiter.arbitrate(
            now, motion, status, decision, self._region().clearance((state.x, state.y))
        )
        if result.command.hold:
            hold = self.supervisor.hold_posture
            assert hold is not None, "latched without a hold posture"
            executed = WholeBodyCommand(
                STAND_STILL, dict(zip(UPPER_BODY_JOINTS, hold[self._upper], strict=True))
            )
        elif decision is not None and not decision.allows_nominal:
            assert self.l2 is not None
            targets = dict(command.joint_targets or {})
            arm = self.l2.arm_targets(data, result.command.ee_velocity, self._tick_s)
            targets.update(zip(RIGHT_ARM_JOINTS, arm.tolist(), strict=True))
            executed = WholeBodyCommand(STAND_STILL, targets)
        else:
            b = result.command.base
            executed = WholeBodyCommand(VelocityCommand(b.vx, b.vy, b.yaw_rate), command.joint_targets,
                                        command.hand_targets)  # fmt: skip
        tick = round(now / self.controller.model.opt.timestep / self.controller.policy.decimation)
        for fault in self.faults:
            fault.apply(self.controller.model, data, tick)
        report = self.controller.step(data, executed)
        self.ticks += 1
        return WholeBodyTick(status, result, report)
