"""Start states with an object already in a robot hand, established by physics.

The place and handover tasks start where a pick ends. Two starts, chosen per class
(:func:`start_kind`); no weld or kinematic attachment survives either:

``"grasp"`` (:data:`GRASP_START_CLASSES`): the object held in the closed grasp the grasp skill ends in
(:data:`~roboassist_vla.grasping.styles.GRASP_STYLES`: palm pose relative to the object, closed
finger shape), lifted over the table. Built in three physical stages:

1. the arm is put (IK, then written to ``qpos``) at the grasp pose around the object's carry pose, the
   hand open (its pre-shape);
2. the fingers close over :data:`CLOSE_S` while a soft, damped spring with gravity compensation (an
   external wrench) supports the object near its carry pose, as the table does while the grasp expert
   closes: the fingers push the object into the grasp instead of closing through it (a pin would let
   them interpenetrate, and such a "grasp" never lets go);
3. the support is removed and the system settles for :data:`SETTLE_S` (+ :data:`CREEP_WINDOW_S`)
   under gravity and friction alone.

``"palm"`` (:data:`PALM_START_CLASSES`): the flat and thin classes whose grasp does not hold them yet
(the pinch, measured: they drop out during stage 3) lie on the open, palm-up hand (forearm level,
wrist rolled a quarter turn) and settle there; releasing means tipping the palm.

Either start is then verified (the object touches the hand and nothing else; for a grasp also: shifted
less than :data:`MAX_SLIP` relative to the palm and no longer sliding faster than
:data:`MAX_CREEP_SPEED`); a start that does not hold raises :class:`InHandStartError`, so an episode
never silently begins with the object dropped. Lengths in metres, angles in radians, times in seconds;
"robot frame" is :mod:`~roboassist_vla.control.robot_frame` (the level pelvis of the per-skill tasks).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

import mink
import mujoco
import numpy as np

from roboassist_vla.control import ArmIK, ArmIKConfig, HandController, PalmTarget, WholeBodyCommand
from roboassist_vla.control.robot_frame import robot_frame_pose
from roboassist_vla.grasping.styles import GRASP_STYLES, GraspStyle, grasp_palm_pose
from roboassist_vla.sim.exceptions import ConfigError, SimError
from roboassist_vla.sim.hands.base import palm_normal_sign
from roboassist_vla.sim.hands.inspire import InspireGeometry
from roboassist_vla.sim.scene.contacts import contact_partners

if TYPE_CHECKING:
    from roboassist_vla.envs.base import RoboAssistEnv

StartKind = Literal["grasp", "palm"]
# Measured (seeds 0-3, both tasks): these stay in their closed grasp (slip < 3 mm). The pinch of the top
# grasps drops gauze, syringe, instrument and drape, and the 1.1 kg aluminum box slides out of the one-hand
# wrap: those need a better grasp (grasping/styles.py) before they can start grasped.
GRASP_START_CLASSES: tuple[str, ...] = ("bottle", "blue_capped_cup")
# Classes that rest stably on the Inspire palm (9 x 7 cm; measured: < 1 cm drift over 2 s, arm held).
PALM_START_CLASSES: tuple[str, ...] = ("gauze", "syringe", "surgical_instrument")
IN_HAND_CLASSES: tuple[str, ...] = GRASP_START_CLASSES + PALM_START_CLASSES
# The grasped object's origin over this robot-frame point per palm orientation (right hand; y mirrored
# for the left), m; the top grasps' turned palms are only reachable closer in at carry height.
CARRY_POINT = {"side": (0.33, -0.12), "top": (0.27, -0.12)}
CARRY_HEIGHT = 0.93  # world height of the grasped object's underside (a 0.8 m table + the 12 cm lift), m
CARRY_JITTER = (0.01, 0.01, 0.01)  # seeded carry position noise per robot-frame axis, m
CARRY_YAW_JITTER = 0.15  # seeded object yaw noise, rad
CLOSE_S = 0.4
SUPPORT_FREQUENCY = 15.0  # rad/s, natural frequency of the support spring while the fingers close
SETTLE_S = 0.3
CREEP_WINDOW_S = 0.1  # after settling, a grasp's hold is judged over this window
MAX_SLIP = 0.04  # m the object may shift in the palm from its supported pose (seating into the grasp)
MAX_CREEP_SPEED = 0.02  # m/s: faster than this after settling, the object is falling out
# Palm-up carry: upper arm slightly forward, forearm level, palm up, at ~0.9 m.
_PALM_CARRY_ANGLES = {"shoulder_pitch_joint": -0.1, "elbow_joint": 0.09}


class InHandStartError(SimError):
    """The object did not stay in the closed hand at reset (``name``, ``reason``)."""

    def __init__(self, name: str, reason: str) -> None:
        super().__init__(f"in-hand start of {name!r} failed: {reason}")


def check_in_hand_class(name: str, field: str) -> None:
    if name not in IN_HAND_CLASSES:
        raise ConfigError(field, name, f"a class with an in-hand start: one of {list(IN_HAND_CLASSES)}")


def start_kind(name: str) -> StartKind:
    """How the class starts in the hand: ``"grasp"`` (closed grasp) or ``"palm"`` (on the open palm)."""
    check_in_hand_class(name, "env.object_class")
    return "grasp" if name in GRASP_START_CLASSES else "palm"


def palm_carry_pose(side: str) -> dict[str, float]:
    """Joint angles of the palm-up carrying posture of ``side``'s arm."""
    roll = palm_normal_sign(side) * math.pi / 2.0  # type: ignore[arg-type]
    return {**{f"{side}_{j}": a for j, a in _PALM_CARRY_ANGLES.items()}, f"{side}_wrist_roll_joint": roll}


@dataclass(frozen=True)
class HeldStart:
    """What the reset established: the start kind, the class's grasp style (its closed shape is the
    hand's state for ``"grasp"``) and the object's pose in the palm frame."""

    kind: StartKind
    style: GraspStyle
    object_in_palm: np.ndarray  # (3,) object origin in the palm site frame, m
    slip: float  # m moved relative to the palm from the supported pose to the start
    creep: float  # m/s relative to the palm at the end of settling


class InHandStart:
    """Puts the object of class ``name`` into ``side``'s hand at reset (see the module doc).

    Args:
        env: the environment whose state is written.
        name: the held object's class.
        side: which hand holds it.
    """

    def __init__(self, env: RoboAssistEnv, name: str, side: str) -> None:
        self.kind = start_kind(name)
        self.env, self.name, self.side = env, name, side
        self.style = GRASP_STYLES[name]
        robot = env.scene.robot
        self.ik = ArmIK(env.model, robot, ArmIKConfig(max_iterations=300, position_tolerance=0.005),
                        mocap_source=env.data)  # fmt: skip
        self.hands = HandController(env.model, robot)
        m = env.model
        obj = env.scene.objects[name]
        self._obj_qpos = m.jnt_qposadr[m.joint(obj.joint).id]
        self._obj_dof = m.jnt_dofadr[m.joint(obj.joint).id]
        self._obj_body = m.body(obj.body).id
        self._obj_geoms = np.array([m.geom(g).id for g in obj.geoms])
        self._hand_geoms = np.array([m.geom(g).id for g in self.hands.hands[side].geoms])
        self._palm_site = m.site(self.hands.hands[side].palm_site).id
        self._rest_height = obj.cls.rest_height

    def carry_pose(self, rng: np.random.Generator) -> mink.SE3:
        """The object's seeded carry pose in the robot frame: over :data:`CARRY_POINT`, upright."""
        x, y = CARRY_POINT[self.style.palm]
        y = y if self.side == "right" else -y
        z = CARRY_HEIGHT + self._rest_height - float(self.env.data.body("pelvis").xpos[2])
        pos = np.array([x, y, z]) + rng.uniform(-1.0, 1.0, 3) * np.asarray(CARRY_JITTER)
        yaw = float(rng.uniform(-CARRY_YAW_JITTER, CARRY_YAW_JITTER))
        return mink.SE3.from_rotation_and_translation(mink.SO3.from_z_radians(yaw), pos)

    def apply(self, rng: np.random.Generator) -> HeldStart:
        """Establish the start (seeded by ``rng``) and verify it; ``env.time`` is reset to 0."""
        held = self._grasp(rng) if self.kind == "grasp" else self._on_palm(rng)
        self.env.time = 0.0
        return held

    def _grasp(self, rng: np.random.Generator) -> HeldStart:
        env, m, d, style = self.env, self.env.model, self.env.data, self.style
        base = robot_frame_pose(d)
        carry = self.carry_pose(rng)
        point, palm, _ = grasp_palm_pose(style, carry)
        ik = self.ik.solve(d.qpos, [PalmTarget(self.side, tuple(point.tolist()), tuple(palm.wxyz.tolist()))])
        if not ik.reachable:
            raise InHandStartError(
                self.name, f"grasp pose unreachable ({ik.position_error[self.side]:.3f} m)"
            )
        env.controller.hold(d, ik.joint_targets)  # the arm there, kinematically, and PD-held; hands open
        world = base @ carry
        pre, closed = np.asarray(style.preshape), np.asarray(style.closed)
        d.qpos[self._obj_qpos : self._obj_qpos + 7] = [*world.translation(), *world.rotation().wxyz]
        d.qvel[self._obj_dof : self._obj_dof + 6] = 0.0
        n_close = round(CLOSE_S / m.opt.timestep)
        for i in range(n_close):
            u = min(1.0, (i + 1) / (0.75 * n_close))  # close, then hold closed against the held object
            hand = self.hands.fraction_targets(self.side, pre + (closed - pre) * u)
            d.xfrc_applied[self._obj_body] = self._support_wrench(world)
            env.controller.step(d, WholeBodyCommand(hand_targets=hand), 1)
        d.xfrc_applied[self._obj_body] = 0.0
        before = self._object_in_palm()
        env._simulate(round(SETTLE_S / m.opt.timestep))
        settled = self._object_in_palm()
        env._simulate(round(CREEP_WINDOW_S / m.opt.timestep))
        after = self._object_in_palm()
        slip = float(np.linalg.norm(after - before))
        creep = float(np.linalg.norm(after - settled)) / CREEP_WINDOW_S
        self._check_hand_only()
        if slip > MAX_SLIP:
            raise InHandStartError(self.name, f"slipped {slip:.3f} m in the hand (> {MAX_SLIP} m)")
        if creep > MAX_CREEP_SPEED:
            raise InHandStartError(self.name, f"still sliding at {creep:.3f} m/s (> {MAX_CREEP_SPEED} m/s)")
        return HeldStart("grasp", style, after, slip, creep)

    def _on_palm(self, rng: np.random.Generator) -> HeldStart:
        """The palm-up carry: the object laid on the palm (seeded yaw noise) and settled."""
        env, m, d = self.env, self.env.model, self.env.data
        env.controller.hold(d, palm_carry_pose(self.side))
        mujoco.mj_forward(m, d)
        palm = d.geom(f"{self.side}_hand_palm_geom")
        normal = palm.xmat.reshape(3, 3)[:, 1] * palm_normal_sign(self.side)  # type: ignore[arg-type]
        surface = palm.xpos + normal * InspireGeometry().palm_half[1]
        center = surface + np.array([0.0, 0.0, self._rest_height + 0.002])
        # The object's x along the palm's long axis, turned by a little seeded noise.
        yaw = math.atan2(palm.xmat[3], palm.xmat[0]) + float(rng.uniform(-1.0, 1.0)) * 0.1
        d.qpos[self._obj_qpos : self._obj_qpos + 7] = [
            *center,
            math.cos(yaw / 2),
            0.0,
            0.0,
            math.sin(yaw / 2),
        ]
        d.qvel[self._obj_dof : self._obj_dof + 6] = 0.0
        mujoco.mj_forward(m, d)
        before = self._object_in_palm()
        env._simulate(round(SETTLE_S / m.opt.timestep))
        after = self._object_in_palm()
        self._check_hand_only()
        return HeldStart("palm", self.style, after, float(np.linalg.norm(after - before)), 0.0)

    def _check_hand_only(self) -> None:
        partners = contact_partners(self.env.data, self._obj_geoms)
        on_hand = np.isin(partners, self._hand_geoms)
        if not on_hand.any():
            raise InHandStartError(self.name, "the object does not touch the hand after settling")
        if not on_hand.all():
            other = self.env.model.geom(int(partners[~on_hand][0])).name
            raise InHandStartError(self.name, f"the object touches {other!r} besides the hand")

    def _support_wrench(self, pose: mink.SE3) -> np.ndarray:
        """A soft, damped spring (world force and torque at the centre of mass) holding the object near
        ``pose`` against gravity: a support the closing fingers push the object on, so they close
        around it, not through it (a pin would let them)."""
        m, d, b = self.env.model, self.env.data, self._obj_body
        w = SUPPORT_FREQUENCY
        vel = d.cvel[b]  # (angular, linear) at the centre of mass, world-aligned
        force = m.body_mass[b] * (
            w * w * (pose.translation() - d.xipos[b]) - 2.0 * w * vel[3:] - m.opt.gravity
        )
        error = (pose.rotation() @ mink.SO3(d.xquat[b]).inverse()).log()
        inertia = d.ximat[b].reshape(3, 3) @ np.diag(m.body_inertia[b]) @ d.ximat[b].reshape(3, 3).T
        torque = inertia @ (w * w * error - 2.0 * w * vel[:3])
        return np.concatenate([force, torque])

    def _object_in_palm(self) -> np.ndarray:
        d = self.env.data
        rot = d.site_xmat[self._palm_site].reshape(3, 3)
        return rot.T @ (d.xpos[self._obj_body] - d.site_xpos[self._palm_site])
