"""The fixed-base body controller: the per-skill task scenes' counterpart of the whole-body controller.

In the per-skill task scenes (grasp, place, handover) the pelvis is held by the scene (a mocap body
or a weld: the issue's "fixed base" mode), so there is no balance to keep and no locomotion policy
to run. This controller takes the same :class:`~roboassist_vla.control.WholeBodyCommand` as
:class:`~roboassist_vla.control.WholeBodyController` and returns the same
:class:`~roboassist_vla.control.TickReport`, so envs, the recorder and the runtime drive both
through one step API. Every body joint is PD-held (:class:`~roboassist_vla.control.joint_pd.JointPD`,
recomputed at every physics step) at its last target: joints named in ``joint_targets`` move, all
others (legs, waist, the idle arm) hold where they were last put, e.g. a ready pose by :meth:`hold`.

A tick is ``physics_steps`` physics steps (the caller's control period, e.g. 16 steps of 1/480 s at
30 fps), unlike the walking controller's fixed 50 Hz policy tick.
"""

from __future__ import annotations

from collections.abc import Mapping

import mujoco

from roboassist_vla.control.exceptions import ControlConfigError
from roboassist_vla.control.hand_servos import HandServos
from roboassist_vla.control.joint_pd import JointPD, PDGains
from roboassist_vla.control.locomotion_policy import STAND_STILL
from roboassist_vla.control.whole_body_controller import TickReport, WholeBodyCommand
from roboassist_vla.sim.robot import G1Model


class FixedBaseController:
    """Joint PD on the 29 body joints and the hands' servos for a robot whose pelvis the scene holds.

    Args:
        model: a compiled scene whose robot has no free joint (pelvis welded or mocap).
        robot: the robot's names (hand actuators).
        physics_steps: physics steps per :meth:`step` (>= 1).
        gains: PD gains per joint group (N m/rad, N m s/rad).
    """

    def __init__(
        self, model: mujoco.MjModel, robot: G1Model, physics_steps: int = 1, gains: PDGains | None = None
    ) -> None:
        if physics_steps < 1:
            raise ControlConfigError("physics_steps", physics_steps, "an integer >= 1")
        if model.body("pelvis").jntnum > 0:
            raise ControlConfigError("robot.floating_base", True, "a fixed (welded or mocap) pelvis")
        self.model = model
        self.physics_steps = physics_steps
        self.pd = JointPD(model, gains)
        self.hands = HandServos(model, robot.hand_actuators)

    def hold(self, data: mujoco.MjData, posture: Mapping[str, float]) -> None:
        """Put the body joints named in ``posture`` there (rad; kinematically, no dynamics) and make the
        current configuration of all 29 the PD targets; open the hands."""
        for joint, angle in posture.items():
            if joint not in self.pd.joint_index:
                raise ControlConfigError("posture", joint, "a body joint of the G1")
            data.qpos[self.model.joint(joint).qposadr[0]] = angle
        self.pd.hold_current(data)
        self.hands.open(data)

    def step(
        self, data: mujoco.MjData, command: WholeBodyCommand, physics_steps: int | None = None
    ) -> TickReport:
        """Apply ``command`` and advance ``physics_steps`` physics steps (default: the configured tick).

        Raises:
            ControlConfigError: a base velocity was commanded (the base is fixed), or a target names
                a joint or hand actuator the robot does not have.
        """
        if not command.base_velocity.is_stand_still:
            raise ControlConfigError("base_velocity", command.base_velocity, "zero: the base is fixed")
        index = self.pd.joint_index
        for joint, target in command.joint_targets.items():
            if joint not in index:
                raise ControlConfigError("joint_targets", joint, "a body joint of the G1")
            self.pd.targets[index[joint]] = target
        self.hands.apply(data, command.hand_targets)
        for _ in range(self.physics_steps if physics_steps is None else physics_steps):
            self.pd.apply(data)
            mujoco.mj_step(self.model, data)
        return TickReport(command=STAND_STILL, q_target=self.pd.targets.copy())
