"""The held start of a two-hand class (``ObjectClass.hands == 2``: the aluminium box, the surgical
drape): the object carried in both hands, in the grasp the two-hand grasp skill ends in
(:data:`~roboassist_vla.grasping.bimanual_styles.BIMANUAL_STYLES`), established by physics as
:class:`~roboassist_vla.envs.in_hand.InHandStart`'s grasp start is:

1. both arms are put (one IK solve, then written to ``qpos``) at the grasp poses around the object's
   carry pose (:func:`~roboassist_vla.grasping.bimanual_styles.bimanual_palm_poses`, the box's palms
   just under its handles, the drape's palms at its end faces), the hands in their preshape;
2. over :data:`~roboassist_vla.envs.in_hand.CLOSE_S` the arms' PD targets move to the closed grasp
   poses (box: palms pressed up against the handles; drape: palms driven into the end faces, the
   squeeze) and the fingers close, while the soft support spring of the one-hand start holds the
   object near its carry pose;
3. the support is removed and the system settles under gravity and friction alone.

The start is then verified (the object touches the two hands only, moved less than
:data:`~roboassist_vla.envs.in_hand.MAX_SLIP` relative to each palm and no longer slides faster than
:data:`~roboassist_vla.envs.in_hand.MAX_CREEP_SPEED`); a start that does not hold raises
:class:`~roboassist_vla.envs.in_hand.InHandStartError`. Lengths in metres, times in seconds; "robot
frame" is :mod:`~roboassist_vla.control.robot_frame` (the level pelvis of the per-skill tasks).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import mink
import mujoco
import numpy as np

from roboassist_vla.control import ArmIK, ArmIKConfig, HandController, PalmTarget, WholeBodyCommand
from roboassist_vla.control.robot_frame import robot_frame_pose
from roboassist_vla.envs.in_hand import (
    CLOSE_S,
    CREEP_WINDOW_S,
    MAX_CREEP_SPEED,
    MAX_SLIP,
    SETTLE_S,
    InHandStart,
    InHandStartError,
)
from roboassist_vla.grasping.bimanual_styles import (
    BIMANUAL_STYLES,
    CARRY_POSTURE,
    POSTURE_COST,
    SIDES,
    BimanualGraspStyle,
    bimanual_palm_poses,
)
from roboassist_vla.sim.exceptions import ConfigError

if TYPE_CHECKING:
    from roboassist_vla.envs.base import RoboAssistEnv

# The carried object's origin over this robot-frame point (forward, left), m: where the two-hand grasp
# takes it on the sterile table (tasks.BIMANUAL_GRASP_SPAWN, its top 0.8 m high as the handover table's),
# so the arms are in the posture the grasp reaches; PlaceEnv docks the robot with it over the target.
TWO_HAND_CARRY_POINT = (0.35, 0.0)
# The object's underside above the handover table's top while carried, m: the grasp's lift as it ends
# (lifted 0.15-0.18 m, the arms sag to 0.12-0.16 m, grasping/bimanual_styles.py). Measured: every start
# of seeds 0-49 held for both classes (bench/place_handover.py); on seeds 0, 5, ..., 45 slip <= 2.3 mm
# and creep <= 3.5 mm/s, against MAX_SLIP 4 cm and MAX_CREEP_SPEED 2 cm/s.
TWO_HAND_CARRY_LIFT = 0.12
TWO_HAND_CARRY_JITTER = (0.01, 0.01, 0.005)  # seeded carry position noise per robot-frame axis, m
# m (robot-frame forward) the object sits ahead of its grasp spot in the palms at the start, by class.
# The drape held at its grasp spot touches the left elbow's capsule (its near left corner, 26 cm ahead
# of the pelvis, against the capsule's end; every seed 0-5); the squeezing palms hold it as well 3 cm
# further out. (Before the support spring read the carry pose, its first-step kick slid the drape
# 1.5-5 cm forward in the palms, which hid this.)
CARRY_AHEAD: dict[str, float] = {"surgical_drape": 0.03}
TWO_HAND_CARRY_YAW_JITTER = 0.05  # seeded object yaw noise, rad (the grasps hold within 0.1 rad)


@dataclass(frozen=True)
class TwoHandHeldStart:
    """What the two-hand reset established: the class's two-hand grasp style, the arms' PD targets of
    the closed grasp (the joints' squeeze or press lives in their tracking error, so a policy or expert
    that takes over must keep commanding them), and the hold's measurements."""

    style: BimanualGraspStyle
    arm_targets: dict[str, float]  # joint name -> rad, both arms
    slip: float  # m, the larger shift relative to a palm from the supported pose to the start
    creep: float  # m/s, the larger speed relative to a palm at the end of settling


def check_two_hand_class(name: str, field: str) -> None:
    if name not in BIMANUAL_STYLES:
        raise ConfigError(field, name, f"a two-hand class: one of {list(BIMANUAL_STYLES)}")


class TwoHandStart(InHandStart):
    """Puts the two-hand object of class ``name`` into both hands at reset (see the module doc).

    Reuses :class:`InHandStart`'s support spring (``_support_wrench``) and contact check
    (``_check_hand_only``, here with both hands' geoms); it sets the attributes those read itself, as
    the one-hand initialiser only takes one-hand classes.

    Args:
        env: the environment whose state is written (its action drives both arms).
        name: the carried object's class.
        table_top_geom: id of the top geom of the table the object is carried over.

    Attributes:
        two_hand_style: the class's two-hand grasp (a test may replace it).
    """

    def __init__(self, env: RoboAssistEnv, name: str, table_top_geom: int) -> None:
        check_two_hand_class(name, "env.object_class")
        self.env, self.name, self.side = env, name, "both"
        self.two_hand_style = BIMANUAL_STYLES[name]
        robot, m = env.scene.robot, env.model
        self.ik = ArmIK(m, robot, ArmIKConfig(max_iterations=300, position_tolerance=0.005,
                                              posture_cost=POSTURE_COST),
                        rest_pose=CARRY_POSTURE, mocap_source=env.data)  # fmt: skip
        self.hands = HandController(m, robot)
        obj = env.scene.objects[name]
        self._obj_qpos = m.jnt_qposadr[m.joint(obj.joint).id]
        self._obj_dof = m.jnt_dofadr[m.joint(obj.joint).id]
        self._obj_body = m.body(obj.body).id
        self._obj_geoms = np.array([m.geom(g).id for g in obj.geoms])
        self._hand_geoms = np.concatenate([[m.geom(g).id for g in self.hands.hands[s].geoms] for s in SIDES])
        self._palm_sites = [m.site(self.hands.hands[s].palm_site).id for s in SIDES]
        self._rest_height = obj.cls.rest_height
        self._top_geom = table_top_geom

    def carry_pose(self, rng: np.random.Generator) -> mink.SE3:
        """The object's seeded carry pose in the robot frame: over :data:`TWO_HAND_CARRY_POINT`,
        :data:`TWO_HAND_CARRY_LIFT` above the table top, its ends to the robot's left and right."""
        d, m, top = self.env.data, self.env.model, self._top_geom
        top_z = float(d.geom_xpos[top][2] + m.geom_size[top][2])
        z = top_z + TWO_HAND_CARRY_LIFT + self._rest_height - float(d.body("pelvis").xpos[2])
        pos = np.array([*TWO_HAND_CARRY_POINT, z]) + rng.uniform(-1.0, 1.0, 3) * np.asarray(
            TWO_HAND_CARRY_JITTER
        )
        # The object's x axis (through its two ends) to the robot's left, as the grasp takes it.
        yaw = math.pi / 2.0 + float(rng.uniform(-TWO_HAND_CARRY_YAW_JITTER, TWO_HAND_CARRY_YAW_JITTER))
        return mink.SE3.from_rotation_and_translation(mink.SO3.from_z_radians(yaw), pos)

    def _solve(self, qpos: np.ndarray, poses: dict[str, tuple[np.ndarray, mink.SO3]]) -> dict[str, float]:
        targets = [PalmTarget(s, tuple(p.tolist()), tuple(r.wxyz.tolist())) for s, (p, r) in poses.items()]
        ik = self.ik.solve(qpos, targets)
        if not ik.reachable:
            worst = max(ik.position_error.values())
            raise InHandStartError(self.name, f"two-hand grasp pose unreachable ({worst:.3f} m)")
        return ik.joint_targets

    def apply(self, rng: np.random.Generator) -> TwoHandHeldStart:  # type: ignore[override]
        """Establish the start (seeded by ``rng``) and verify it; ``env.time`` is reset to 0."""
        env, m, d, style = self.env, self.env.model, self.env.data, self.two_hand_style
        base = robot_frame_pose(d)
        carry = self.carry_pose(rng)
        # The palms grip the object as if it lay CARRY_AHEAD further back: it sits that far ahead in them.
        ahead = CARRY_AHEAD.get(self.name, 0.0)
        grip = mink.SE3.from_translation(np.array([-ahead, 0.0, 0.0])) @ carry
        # Open: the box's palms ``below`` under the handles, the drape's palms at their end faces.
        open_poses = bimanual_palm_poses(style, grip, up=-style.below)
        closed_poses = bimanual_palm_poses(style, grip, out=-style.squeeze, up=style.press)
        open_q = self._solve(d.qpos, open_poses)
        env.controller.hold(d, open_q)
        closed_q = self._solve(d.qpos, closed_poses)
        world = base @ carry
        d.qpos[self._obj_qpos : self._obj_qpos + 7] = [*world.translation(), *world.rotation().wxyz]
        d.qvel[self._obj_dof : self._obj_dof + 6] = 0.0
        # The support spring reads the object's xipos: from the carry pose just written, not from where
        # the scene put it (left stale, the first step's ~2 kN kick threw the box past the fingers, which
        # then closed behind its handles: no box start held at the handover station).
        mujoco.mj_forward(m, d)
        pre, closed = np.asarray(style.preshape), np.asarray(style.closed)
        n_close = round(CLOSE_S / m.opt.timestep)
        for i in range(n_close):
            u = min(1.0, (i + 1) / (0.75 * n_close))  # close, then hold closed against the object
            arms = {j: open_q[j] + (closed_q[j] - open_q[j]) * u for j in closed_q}
            hands = {
                k: v
                for s in SIDES
                for k, v in self.hands.fraction_targets(s, pre + (closed - pre) * u).items()
            }
            d.xfrc_applied[self._obj_body] = self._support_wrench(world)
            env.controller.step(d, WholeBodyCommand(joint_targets=arms, hand_targets=hands), 1)
        d.xfrc_applied[self._obj_body] = 0.0
        before = self._object_in_palms()
        env._simulate(round(SETTLE_S / m.opt.timestep))
        settled = self._object_in_palms()
        env._simulate(round(CREEP_WINDOW_S / m.opt.timestep))
        after = self._object_in_palms()
        slip = float(np.max(np.linalg.norm(after - before, axis=1)))
        creep = float(np.max(np.linalg.norm(after - settled, axis=1))) / CREEP_WINDOW_S
        self._check_hand_only()
        if slip > MAX_SLIP:
            raise InHandStartError(self.name, f"slipped {slip:.3f} m in the hands (> {MAX_SLIP} m)")
        if creep > MAX_CREEP_SPEED:
            raise InHandStartError(self.name, f"still sliding at {creep:.3f} m/s (> {MAX_CREEP_SPEED} m/s)")
        env.time = 0.0
        return TwoHandHeldStart(style, dict(closed_q), slip, creep)

    def _object_in_palms(self) -> np.ndarray:
        """(2, 3): the object's origin in each palm site's frame (left, right), m."""
        d = self.env.data
        pos = d.xpos[self._obj_body]
        return np.array([d.site_xmat[s].reshape(3, 3).T @ (pos - d.site_xpos[s]) for s in self._palm_sites])
