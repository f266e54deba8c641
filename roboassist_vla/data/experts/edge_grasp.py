"""The edge grasp of flat objects (gauze, folded drape) for :class:`~roboassist_vla.envs.tasks.GraspEnv`.

Nothing gets under a flat box lying on a table, so the expert does what a person does: drag it to
the table's near edge until it overhangs, then pinch the overhang and lift. The hand stays palm down
(GraspExpert's top pose) throughout, on :class:`~roboassist_vla.data.experts.grasp.GraspExpert`'s
machinery (Cartesian palm goals, phase advance, seeded timing, preshape -> closed hand blend):

1. ``reach``: the hand over the object's far side, the four fingers curled into a hook, the thumb
   out of the way in the palm plane.
2. ``lower``: the hooked fingertips down behind the far side, just above the table.
3. ``rake``: toward the robot along the object's centre line, the hook dragging the far face, until
   the object overhangs the table edge by :attr:`EdgeGraspStyle.overhang` (measured every step).
4. ``raise``: the hook up off the table, from where the hand is.
5. ``pregrasp``: the claw's thumb post (:data:`~roboassist_vla.control.hand_control.PINCH`'s thumb:
   opposed and flexed, 4.1 cm under the palm) set in the air out in front of the overhang.
6. ``drop``: down, the post below the table top in front of the table's edge face.
7. ``insert``: in toward the table, the post sliding under the overhang, the open fingers above it.
8. ``close``: the fingers curl down onto the object's top: the object is clamped between the post
   under its outer edge and the fingertips on its top further in, its centre of mass between them.
9. ``lift``: up and a little back; ``hold`` keeps the pose.

Why palm down, measured: a hand hanging fingers-down at the table edge (the "thumb under, fingers on
top" pinch of a person) needs the elbow tucked in, where the upper arm runs into the torso (shoulder
roll stuck at ~0.25 rad, the palm 4-15 cm off its goal); palm down, the right arm reaches the edge at
table height all along y = -0.06..-0.22 m (IK, 0 mm residual) and the far side of the gauze
(<= 0.44 m ahead of the pelvis on 49/50 seeds) with the hook.

Frames: the *edge frame* has its origin on the table's near edge line (the point nearest the pelvis)
at the top surface height, x into the table, y along the edge (left), z up; it is computed from the
table top geom's pose, so the per-episode table jitter is honoured. Lengths in metres, angles in
radians, times in control steps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import mink
import mujoco
import numpy as np

from roboassist_vla.control.exceptions import ControlConfigError
from roboassist_vla.control.hand_control import PINCH
from roboassist_vla.control.robot_frame import in_robot_frame, robot_frame_pose
from roboassist_vla.data.experts.arm_script import GraspTiming
from roboassist_vla.data.experts.grasp import GraspExpert
from roboassist_vla.grasping.styles import with_style
from roboassist_vla.sim.scene.tables import STERILE_TABLE

if TYPE_CHECKING:
    from roboassist_vla.envs.tasks import GraspEnv

_N_FINGERS = 4
_POST = PINCH.fractions[:2]  # the claw's thumb: opposed and flexed, a post under the palm


@dataclass(frozen=True)
class TableEdge:
    """The table's near edge in the robot frame: ``origin`` (3,) on the edge line at the top surface,
    ``inward`` (3,) horizontal unit vector into the table, ``along`` = z x ``inward``."""

    origin: np.ndarray
    inward: np.ndarray
    along: np.ndarray

    def to_robot(self, point: np.ndarray) -> np.ndarray:
        """An edge-frame point (x into the table, y along the edge, z up; m) in the robot frame."""
        p = np.asarray(point, dtype=float)
        return self.origin + p[0] * self.inward + p[1] * self.along + np.array([0.0, 0.0, p[2]])

    def from_robot(self, point: np.ndarray) -> np.ndarray:
        """A robot-frame point (m) in the edge frame."""
        d = np.asarray(point, dtype=float) - self.origin
        return np.array([d @ self.inward, d @ self.along, d[2]])

    def yaw_of(self, rotation: mink.SO3) -> float:
        """The yaw (rad) of a robot-frame orientation's x axis, measured in the edge frame."""
        x = rotation.as_matrix()[:, 0]
        return math.atan2(float(x @ self.along), float(x @ self.inward))


def table_edge(model: mujoco.MjModel, data: mujoco.MjData, top_geom: str) -> TableEdge:
    """The side of the box ``top_geom`` that faces the robot (its outward normal nearest -x of the
    robot frame), at the top surface, in the robot frame."""
    g = model.geom(top_geom).id
    world = mink.SE3.from_rotation_and_translation(
        mink.SO3.from_matrix(data.geom_xmat[g].reshape(3, 3)), data.geom_xpos[g]
    )
    top = robot_frame_pose(data).inverse() @ world
    rot = top.rotation().as_matrix()
    half = model.geom_size[g]
    # The four side faces' outward normals (horizontal) and distances from the top's centre.
    faces = [(sign * rot[:, axis], float(half[axis])) for axis in (0, 1) for sign in (1.0, -1.0)]
    outward, reach = min(faces, key=lambda face: face[0][0])
    outward = np.array([outward[0], outward[1], 0.0]) / np.linalg.norm(outward[:2])
    centre = top.translation() + np.array([0.0, 0.0, half[2]])
    on_edge = centre + outward * reach
    inward = -outward
    along = np.cross([0.0, 0.0, 1.0], inward)
    # The edge point nearest the pelvis (the robot-frame origin), at the top surface.
    origin = on_edge + along * float((np.zeros(3) - on_edge) @ along)
    origin[2] = centre[2]
    return TableEdge(origin, inward, along)


def box_span_on_line(centre: np.ndarray, yaw: float, half: np.ndarray, y: float) -> tuple[float, float]:
    """Where the line {y = ``y``} of a plane crosses a rectangle (centre (2,), yaw rad, half sizes
    (2,)), as (x_min, x_max); (nan, nan) when it misses. All in one planar frame, m."""
    c, s = math.cos(yaw), math.sin(yaw)
    # Rectangle coordinates u of the line point (x, y): u = d + slope * (x - centre_x).
    slope = np.array([c, -s])
    d = (y - centre[1]) * np.array([s, c])
    lo, hi = -math.inf, math.inf
    for i in range(2):
        if abs(slope[i]) < 1e-9:
            if abs(d[i]) > half[i]:
                return math.nan, math.nan
            continue
        a, b = sorted(((-half[i] - d[i]) / slope[i], (half[i] - d[i]) / slope[i]))
        lo, hi = max(lo, a), min(hi, b)
    if lo > hi:
        return math.nan, math.nan
    return float(centre[0] + lo), float(centre[0] + hi)


@dataclass(frozen=True)
class EdgeGraspStyle:
    """How to drag a flat box to the edge and pinch its overhang.

    Attributes:
        overhang: how far the object is dragged past the table edge along its centre line, m.
        rake_curl: the four fingers' flexion (fraction) while raking: their tips hook down behind the
            object's far side, the distal phalanges pointing down and back toward the palm. At 0.56
            (distal near vertical) the dragged tips yield and ride over the corner of a turned gauze
            (48/50 on seeds 0-49); at 0.7, 49/50.
        rake_clearance: the fingertips come down this far beyond the object's far side, m.
        rake_height: fingertip clearance above the table while raking, m.
        rake_press: the rake's goal lies this far lower than the lowered fingertips, m: the tracking
            arm lifts the hand ~1.5 cm as it starts to pull (measured, goal at table height), which
            lets the hook ride over a 1.5 cm gauze; aimed into the table, the tips stay on it.
        rake_speed: the palm's speed while raking, as a fraction of the episode's arm speed.
        rake_extra: the rake goal lies this far beyond the drag the overhang needs, m (the rake stops
            on the overhang itself, measured every step): the hook starts ~2.3 cm behind the far face
            and the pressed hand lags its commanded pose by ~2 cm.
        rake_settle_steps: control steps the rake goes on after its commanded pose has arrived.
        post_inset: the thumb post's centre stops this far out from the table's edge face, m.
        post_drop: the thumb post's centre passes this far below the table top (under the overhang), m.
        post_standoff: the post waits this far out from the overhang's outer edge before it slides in, m.
        pinch_yaw: turn of the palm about the vertical from "fingers into the table", rad.
        finger_close: the closed fraction of the four fingers (they stop on the object's top).
        lift: how far to lift, m; ``retreat``: how far back (out from the table) while lifting, m.
        jitter: max seeded noise of the pinch point per edge-frame axis, m.
    """

    # The rake stops at 2.6 cm; the object coasts on 1-1.5 cm (measured) to ~4 cm: the thumb post needs
    # >= 3 cm under it, and a 10 cm gauze tips off past 5 cm (stopped at 4 cm it coasted to 6-9 cm and
    # fell on 6/12 seeds).
    overhang: float = 0.026
    rake_curl: float = 0.7
    rake_clearance: float = 0.015
    rake_height: float = 0.003
    rake_press: float = 0.015
    rake_speed: float = 0.4
    rake_extra: float = 0.07
    rake_settle_steps: int = 8
    post_inset: float = 0.008
    post_drop: float = 0.016
    post_standoff: float = 0.025
    # Fingers turned 0.3 rad to the left: straight into the table the arm ends 1.4 cm short of the
    # pre-grasp when the gauze lies nearer the midline (y > -0.1 m); seeds 0-15: 14/16 -> 16/16.
    pinch_yaw: float = 0.3
    finger_close: float = 0.7
    lift: float = 0.16
    retreat: float = 0.04
    jitter: tuple[float, float, float] = (0.003, 0.004, 0.001)


# The drape (25 x 18 x 3.5 cm, 0.35 kg) is not edge-grasped: its far side lies 0.46-0.56 m ahead, past
# the hook's 0.45 m reach; dragging it by palm friction needs ~38 N down (the palm gives ~15 N); and it is
# thicker than the 3.2 cm gap under the palm with the thumb post set. It is a two-hand class.
EDGE_GRASP_STYLES: dict[str, EdgeGraspStyle] = {"gauze": EdgeGraspStyle()}

_RAKE_PHASES = ("reach", "lower", "rake", "raise")


def _top_frame(edge: TableEdge, yaw: float) -> mink.SO3:
    """Palm down, fingers (site x) into the table turned ``yaw`` about the vertical, palm normal (site
    y) down, thumb side (site z) = x cross y: GraspExpert's top pose, in the robot frame."""
    fingers = mink.SO3.from_z_radians(yaw).apply(edge.inward)
    down = np.array([0.0, 0.0, -1.0])
    return mink.SO3.from_matrix(np.column_stack([fingers, down, np.cross(fingers, down)]))


def hand_points(
    model: mujoco.MjModel, site: str, sites: tuple[str, ...], joint_angles: dict[str, float]
) -> np.ndarray:
    """Positions (len(sites), 3) of ``sites`` in the frame of ``site`` with the hand joints at
    ``joint_angles`` (rad; coupled joints follow their joint equalities), by forward kinematics on a
    scratch copy of the state (m)."""
    data = mujoco.MjData(model)
    for joint, angle in joint_angles.items():
        data.qpos[model.joint(joint).qposadr[0]] = angle
    for e in range(model.neq):
        if model.eq_type[e] == mujoco.mjtEq.mjEQ_JOINT and model.eq_active0[e]:
            follower, leader = model.eq_obj1id[e], model.eq_obj2id[e]
            a, b = model.jnt_qposadr[leader], model.jnt_qposadr[follower]
            x = data.qpos[a] - model.qpos0[a]
            data.qpos[b] = model.qpos0[b] + sum(c * x**k for k, c in enumerate(model.eq_data[e, :5]))
    mujoco.mj_kinematics(model, data)
    ref = data.site(site)
    rot = ref.xmat.reshape(3, 3)
    return np.array([rot.T @ (data.site(s).xpos - ref.xpos) for s in sites])


class EdgeGraspExpert(GraspExpert):
    """Scripted drag-to-edge, pinch and lift of a flat ``env.target`` in a :class:`GraspEnv`.

    Args:
        env: the environment the expert drives.
        edge_style: overrides the class's :data:`EDGE_GRASP_STYLES` entry.
        timing: speeds and durations (:class:`GraspTiming`).
    """

    phases = ("reach", "lower", "rake", "raise", "pregrasp", "drop", "insert", "close", "lift", "hold")

    def __init__(
        self, env: GraspEnv, edge_style: EdgeGraspStyle | None = None, timing: GraspTiming | None = None
    ) -> None:
        if edge_style is None and env.target not in EDGE_GRASP_STYLES:
            raise ControlConfigError("env.target", env.target, f"one of {list(EDGE_GRASP_STYLES)}")
        self.edge_style = edge_style or EDGE_GRASP_STYLES[env.target]
        parts = env.scene.objects[env.target].cls.parts
        if len(parts) != 1 or parts[0].type != mujoco.mjtGeom.mjGEOM_BOX:
            raise ControlConfigError("env.target", env.target, "a class made of one box")
        self.half = np.asarray(parts[0].size, dtype=float)  # half sizes, object frame, m
        fingers = (self.edge_style.finger_close,) * _N_FINGERS
        # GraspExpert blends preshape -> closed in its ``close`` phase: the claw's thumb post with the
        # fingers open, then the fingers curl onto the object's top.
        style = with_style(env.target, preshape=(*_POST, *(0.0,) * _N_FINGERS), closed=(*_POST, *fingers))
        super().__init__(env, style=style, timing=timing)
        self.rake_shape = (0.0, 0.0, *(self.edge_style.rake_curl,) * _N_FINGERS)  # thumb out of the way
        self._measure_hand()

    def _measure_hand(self) -> None:
        """The thumb post's tip (pinch shape) and the hooked fingertips (rake shape), palm-site frame."""
        hand = self.env.scene.robot.right_hand if self.side == "right" else self.env.scene.robot.left_hand
        model = self.env.model

        def points(fractions: tuple[float, ...]) -> np.ndarray:
            targets = self.hands.fraction_targets(self.side, fractions)
            angles = {model.joint(model.actuator(a).trnid[0]).name: q for a, q in targets.items()}
            return hand_points(model, hand.palm_site, hand.fingertip_sites, angles)

        self.post_tip = points(self.style.preshape)[0]
        rake = points(self.rake_shape)[1:]
        self.hook_tip = rake[np.argmax(rake[:, 1])]  # the hooked tip reaching lowest (site y is down)
        self.thumb_radius = float(model.geom_size[model.geom(hand.geoms[1]).id][0])  # thumb metacarpal
        self.finger_radius = float(model.geom_size[model.geom(hand.geoms[-1]).id][0])  # a finger capsule

    # ------------------------------------------------------------------------------------ episode
    def _on_reset(self) -> None:
        super()._on_reset()
        self._pinch_jitter = self.rng.uniform(-1.0, 1.0, size=3) * np.asarray(self.edge_style.jitter)
        self._last_info: dict[str, Any] | None = None
        self._arm_speed = self.arm.cfg.max_speed
        self._rake_settled = 0

    # ------------------------------------------------------------------------------------ geometry
    def edge(self) -> TableEdge:
        """The sterile table's near edge now (robot frame)."""
        return table_edge(self.env.model, self.env.data, self.env.scene.tables[STERILE_TABLE].top_geom)

    def object_in_edge(self, info: dict[str, Any], edge: TableEdge) -> tuple[np.ndarray, float]:
        """The object's origin (edge frame, m) and yaw in the edge frame (rad)."""
        pose = in_robot_frame(self.env.data, info["object_poses"][self.env.target])
        return edge.from_robot(pose.translation()), edge.yaw_of(pose.rotation())

    def span(self, info: dict[str, Any], edge: TableEdge) -> tuple[np.ndarray, float, float]:
        """The object's origin (edge frame) and its (near, far) extent along its centre line (m)."""
        centre, yaw = self.object_in_edge(info, edge)
        near, far = box_span_on_line(centre[:2], yaw, self.half[:2], float(centre[1]))
        return centre, near, far

    def overhang(self, info: dict[str, Any]) -> float:
        """How far the object reaches past the table edge along its centre line (m; < 0: short of it)."""
        return -self.span(info, self.edge())[1]

    def _site_goal(
        self, edge: TableEdge, rotation: mink.SO3, local: np.ndarray, point_e: np.ndarray
    ) -> np.ndarray:
        """The palm-site position (robot frame) that puts the hand point ``local`` (site frame) at the
        edge-frame point ``point_e``."""
        return edge.to_robot(point_e) - rotation.apply(local)

    def _set_goal(self, info: dict[str, Any]) -> None:
        s, qpos = self.edge_style, self.env.data.qpos
        self._goal_set = True
        if self.phase in ("close", "hold"):
            return
        edge = self.edge()
        self.arm.cfg.max_speed = self._arm_speed * (s.rake_speed if self.phase == "rake" else 1.0)
        if self.phase in ("raise", "lift"):
            up, back = (s.lift, s.retreat) if self.phase == "lift" else (0.05, 0.0)
            if self.phase == "raise":  # from where the hand is: the rake goal (and the commanded pose,
                # which the pressed hand lags by ~2 cm) lie further back and would drag on
                self.arm.goals[self.side] = self.arm.palm_in_world(qpos, self.side)
            self._shift_goal(
                self.ik.base_pose(qpos).rotation().apply(np.array([0.0, 0.0, up]) - back * edge.inward)
            )
            return
        centre, near, far = self.span(info, edge)
        top = centre[2] + self.half[2]
        if self.phase in _RAKE_PHASES:
            rotation = _top_frame(edge, 0.0)
            x = far + s.rake_clearance + self.finger_radius
            z = (top + 0.03) if self.phase == "reach" else (self.finger_radius + s.rake_height)
            if self.phase == "rake":
                x -= near + s.overhang + s.rake_extra  # the drag the overhang needs, and some more
                z -= s.rake_press
            goal = self._site_goal(edge, rotation, self.hook_tip, np.array([x, centre[1], z]))
        else:  # pregrasp, drop, insert: the thumb post out in front of the overhang, then under it
            rotation = _top_frame(edge, s.pinch_yaw)
            inside = -(s.post_inset + self.thumb_radius)
            x = min(near - s.post_standoff, inside) if self.phase != "insert" else inside
            z = -(s.post_drop) if self.phase != "pregrasp" else top + 0.04
            point = np.array([x, centre[1], z]) + self._pinch_jitter
            goal = self._site_goal(edge, rotation, self.post_tip, point)
        self.arm.set_goal(qpos, self._target(goal, rotation))

    def _maybe_advance(self) -> None:
        info = self._last_info
        if self.phase == "rake" and info is not None:
            # Done when the overhang is reached, or a while after the commanded pose has arrived (the
            # pressed fingertips never reach their goal in the table top; the hand lags it ~2 cm).
            self._rake_settled += int(self.arm.at_goal(self.side, tolerance=1e-3))
            settled = self._rake_settled > self.edge_style.rake_settle_steps
            if settled or self.overhang(info) >= self.edge_style.overhang:
                self.advance()
                self._goal_set = False
                return
        super()._maybe_advance()

    def act(self, obs: dict[str, Any], info: dict[str, Any]) -> np.ndarray:
        self._last_info = info
        raking = self.phase in _RAKE_PHASES
        action = super().act(obs, info)
        if raking:  # the hook shape; GraspExpert's hand blend takes over from the pre-grasp on
            hand = self.hands.fraction_targets(self.side, self.rake_shape)
            action[len(self._arm_joints) :] = np.array(list(hand.values()), dtype=np.float32)
        return action
