"""The simulated surgeon: an articulated capsule human at the operating table, driven kinematically.

Every segment (legs, torso with head, upper arms, forearms, hands) is a mocap body: its pose is
computed here by forward kinematics from a small :class:`SurgeonPose` and written to
``data.mocap_pos`` / ``data.mocap_quat``. Mocap bodies follow their commanded pose exactly and are
not pushed by contacts, so the surgeon behaves like a person who does not yield to the robot; the
robot still feels the contact, and :meth:`Surgeon.contact_force` reads it out.

Surgeon frame: origin on the floor between the feet, +x the facing direction, +z up. An arm hangs
along -z at zero angles; ``flex`` swings it forward (toward +x), ``yaw`` turns the swung arm about
the vertical (positive toward +y), ``elbow`` bends the forearm further forward/up, ``roll`` turns
the hand about the forearm. The palm normal is the hand's local +x: it faces forward with the arm
hanging and faces up with the arm held out horizontally (roll 0), the receiving posture. Lengths
in metres, angles in radians, time in seconds.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field, fields, replace

import mujoco
import numpy as np

from roboassist_vla.sim.exceptions import ConfigError
from roboassist_vla.sim.scene.contacts import contact_normal_force, touching
from roboassist_vla.sim.scene.objects import SURGEON_CONAFFINITY, SURGEON_CONTYPE
from roboassist_vla.sim.scene.regions import Disc, HandoverZone, OrientedBox, ProtectedRegion
from roboassist_vla.sim.scene.tables import TableConfig

SIDES: tuple[str, ...] = ("left", "right")


@dataclass(frozen=True)
class ArmPose:
    """Shoulder yaw and flexion, elbow flexion, hand roll (rad), as in the module docstring."""

    yaw: float = 0.0
    flex: float = 0.0
    elbow: float = 0.0
    roll: float = 0.0


@dataclass(frozen=True)
class SurgeonPose:
    """The animated degrees of freedom: whole-body turn on the spot (rad, from the facing direction)
    and the two arms."""

    body_yaw: float = 0.0
    left: ArmPose = ArmPose()
    right: ArmPose = ArmPose()

    def as_array(self) -> np.ndarray:
        return np.array([self.body_yaw, *_arm_values(self.left), *_arm_values(self.right)])

    @classmethod
    def from_array(cls, values: np.ndarray) -> SurgeonPose:
        return cls(float(values[0]), ArmPose(*map(float, values[1:5])), ArmPose(*map(float, values[5:9])))

    def with_arm(self, side: str, arm: ArmPose) -> SurgeonPose:
        return replace(self, **{side: arm})


def _arm_values(arm: ArmPose) -> list[float]:
    return [getattr(arm, f.name) for f in fields(arm)]


def _mirror(arm: ArmPose) -> ArmPose:
    """The same posture on the other side (yaw and roll change sign)."""
    return ArmPose(-arm.yaw, arm.flex, arm.elbow, -arm.roll)


# Both hands over the patient at about 1.0 m, 0.4 m in front of the surgeon.
_WORK_ARM_RIGHT = ArmPose(yaw=0.35, flex=0.75, elbow=0.85, roll=-1.2)
WORKING = SurgeonPose(0.0, left=_mirror(_WORK_ARM_RIGHT), right=_WORK_ARM_RIGHT)
# The right arm held out forward, forearm level and palm up at ~1.1 m, to receive an object.
RECEIVING_ARM = ArmPose(yaw=-0.1, flex=0.35, elbow=1.2, roll=0.0)
# The right arm of a two-hand receipt (the left mirrors it), as a tray is taken: the upper arm hanging,
# the forearm forward and 0.15 rad down from level, swung in so that the two palms lie side by side,
# their centres 7.6 cm either side of the midline, ~0.31 m ahead and ~1.08 m high (palms tilted 0.15 rad
# toward the giver, the curled fingertips lowest). A two-hand object (the box's 30 cm body, the drape's
# 25 cm) rests across both palms, clear of the robot's hands at its ends. The one-hand receiving arm,
# mirrored and swung in, held the palms 6 cm higher: above the reach of the G1's loaded arms for the
# taller surgeons (the drape slipped out of the squeeze at the top of it).
RECEIVING_ARM_TWO_HAND = ArmPose(yaw=0.38, flex=0.05, elbow=1.37, roll=0.0)
# An arm swung out sideways at shoulder height, into the space next to the surgeon.
REACHING_ARM = ArmPose(yaw=-1.3, flex=1.45, elbow=0.05, roll=0.0)
ARM_RAISED = ArmPose(yaw=-0.4, flex=2.6, elbow=0.2, roll=0.0)


@dataclass
class SurgeonConfig:
    """Where the surgeon stands and how big they are.

    Attributes:
        position: (x, y) on the floor, m; ``None`` puts them at the operating table's near long
            side (the one facing -y in the table frame), ``table_gap`` from its edge.
        facing: heading of the surgeon frame's +x, rad; ``None`` faces the table.
        handover_turn: body turn (rad, + counter-clockwise) the surgeon makes to face the robot
            during a handover; the handover zone is in front of the turned body.
        height_offset: stature change, m: every length of the body (legs, torso, arms; not the hands
            or limb radii) scales by (STATURE + height_offset) / STATURE, feet on the floor.
        table_gap: distance from the table edge to the surgeon's centre when ``position`` is None, m.
        omega_margin: margin of Ω_op around the operating table's footprint, m.
        omega_radius: radius of Ω_op's disc around the surgeon, m.
        zone_half_extents: half sizes of the handover zone box around the receiving palm, m.
        corridor_width: width of the floor corridor into Ω_op that leads to the handover zone, m.
        two_hand_corridor_width: the same for a two-hand handover, m: the robot's hands hold a two-hand
            object at its ends, up to ~0.22 m either side of its middle (the box's palms under its
            handles), their wrists further out.
        dims: body dimensions.
    """

    position: tuple[float, float] | None = None
    facing: float | None = None
    handover_turn: float = -2.0
    height_offset: float = 0.0
    table_gap: float = 0.32
    omega_margin: float = 0.25
    omega_radius: float = 0.5
    zone_half_extents: tuple[float, float, float] = (0.15, 0.15, 0.12)
    corridor_width: float = 0.4
    two_hand_corridor_width: float = 0.7
    dims: SurgeonDims = field(default_factory=lambda: SurgeonDims())

    def __post_init__(self) -> None:
        if not -0.3 <= self.height_offset <= 0.3:
            raise ConfigError(
                "surgeon.height_offset", self.height_offset, "a stature change in [-0.3, 0.3] m"
            )
        if self.omega_radius <= 0.0 or self.omega_margin < 0.0:
            raise ConfigError("surgeon.omega_radius", self.omega_radius, "> 0 (and omega_margin >= 0)")

    def resolve(self, table: TableConfig) -> tuple[np.ndarray, float]:
        """World (x, y) and facing yaw, from the operating table when not given explicitly."""
        if self.position is not None:
            xy = np.asarray(self.position, float)
        else:
            xy = table.to_world((0.0, -(table.width / 2.0 + self.table_gap)))
        facing = self.facing if self.facing is not None else table.yaw + math.pi / 2.0
        return xy, float(facing)


@dataclass(frozen=True)
class SurgeonDims:
    """Body dimensions of an adult of ~1.78 m, m."""

    leg_length: float = 0.9
    leg_radius: float = 0.075
    hip_half_width: float = 0.1
    torso_length: float = 0.5
    torso_radius: float = 0.16
    head_radius: float = 0.11
    shoulder_height: float = 1.42
    shoulder_half_width: float = 0.2
    upper_arm: float = 0.3
    forearm: float = 0.27
    arm_radius: float = 0.045
    hand_half: tuple[float, float, float] = (0.012, 0.045, 0.05)  # palm thickness, width, length

    def scaled(self, stature_change: float) -> SurgeonDims:
        """These dimensions for a body ``stature_change`` m taller: lengths scale, radii and hands do not."""
        k = (STATURE + stature_change) / STATURE
        return replace(
            self, leg_length=self.leg_length * k, hip_half_width=self.hip_half_width * k,
            torso_length=self.torso_length * k, shoulder_height=self.shoulder_height * k,
            shoulder_half_width=self.shoulder_half_width * k, upper_arm=self.upper_arm * k,
            forearm=self.forearm * k,
        )  # fmt: skip


STATURE = 1.78  # m, of the nominal :class:`SurgeonDims`


SCRUBS_RGBA = (0.25, 0.5, 0.55, 1.0)
SKIN_RGBA = (0.85, 0.7, 0.6, 1.0)
GLOVE_RGBA = (0.55, 0.75, 0.9, 1.0)

_SEGMENTS: tuple[str, ...] = (
    "legs", "torso",
    "left_upper_arm", "left_forearm", "left_hand",
    "right_upper_arm", "right_forearm", "right_hand",
)  # fmt: skip


def _rot_z(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _rot_y(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


@dataclass(frozen=True)
class SegmentPose:
    pos: np.ndarray
    rot: np.ndarray


def forward_kinematics(
    pose: SurgeonPose, xy: np.ndarray, facing: float, dims: SurgeonDims, height_offset: float = 0.0
) -> dict[str, SegmentPose]:
    """World pose of every segment's frame; a limb segment's frame sits at its proximal joint with
    the segment along its local -z axis. ``height_offset``: stature change (m, see
    :meth:`SurgeonDims.scaled`); the feet stay on the floor."""
    dims = dims.scaled(height_offset) if height_offset else dims
    base_rot = _rot_z(facing + pose.body_yaw)
    base = np.array([xy[0], xy[1], 0.0])
    out = {
        "legs": SegmentPose(base, base_rot),
        "torso": SegmentPose(base + base_rot @ [0.0, 0.0, dims.leg_length], base_rot),
    }
    for side, arm in (("left", pose.left), ("right", pose.right)):
        lateral = dims.shoulder_half_width if side == "left" else -dims.shoulder_half_width
        shoulder = base + base_rot @ [0.0, lateral, dims.shoulder_height]
        upper_rot = base_rot @ _rot_z(arm.yaw) @ _rot_y(-arm.flex)
        elbow = shoulder + upper_rot @ [0.0, 0.0, -dims.upper_arm]
        fore_rot = upper_rot @ _rot_y(-arm.elbow)
        wrist = elbow + fore_rot @ [0.0, 0.0, -dims.forearm]
        hand_rot = fore_rot @ _rot_z(arm.roll)
        out[f"{side}_upper_arm"] = SegmentPose(shoulder, upper_rot)
        out[f"{side}_forearm"] = SegmentPose(elbow, fore_rot)
        out[f"{side}_hand"] = SegmentPose(wrist, hand_rot)
    return out


def _palm_center_local(dims: SurgeonDims) -> np.ndarray:
    """The palm surface centre in the hand frame (on the palm normal, +x, side)."""
    return np.array([dims.hand_half[0], 0.0, -dims.hand_half[2]])


def forearm_capsule_end(dims: SurgeonDims) -> float:
    """Where the forearm capsule's axis ends, m from the elbow: one radius short of the wrist, so that its
    rounded end closes at the wrist, as a forearm narrows into the wrist, instead of bulging over the palm.

    (Run to the wrist, the capsule's end reached 45 mm into the 100 mm palm and stood 33 mm above it:
    gauze, syringe and instrument tipped into the hand bridged it and the fingertips and slid off, 21-40
    of 50 handovers still in the hand after the retract; 36-50 of 50 with this end. Stature scaling
    (:meth:`Surgeon.set_placement`) scales the radius short too: within 2 mm for +-6 cm.)"""
    return dims.forearm - dims.arm_radius


@dataclass(frozen=True)
class SurgeonInfo:
    """Names of the surgeon's parts in a compiled model."""

    bodies: tuple[str, ...]  # one mocap body per segment, in :data:`_SEGMENTS` order
    geoms: tuple[str, ...]
    hand_geoms: dict[str, tuple[str, ...]]
    palm_sites: dict[str, str]


def add_surgeon(spec: mujoco.MjSpec, pose: dict[str, SegmentPose], dims: SurgeonDims) -> SurgeonInfo:
    """Add the surgeon's mocap segments at the segment poses ``pose`` (from :func:`forward_kinematics`)."""
    geoms: list[str] = []
    hand_geoms: dict[str, tuple[str, ...]] = {}
    sites: dict[str, str] = {}
    common = {"contype": SURGEON_CONTYPE, "conaffinity": SURGEON_CONAFFINITY, "friction": [1.0, 0.02, 0.002]}
    for segment in _SEGMENTS:
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, pose[segment].rot.reshape(-1))
        body = spec.worldbody.add_body(
            name=f"surgeon_{segment}", pos=pose[segment].pos.tolist(), quat=quat.tolist(), mocap=True
        )
        names: list[str] = []

        def capsule(name: str, start, end, radius: float, rgba, body=body, names=names) -> None:
            body.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_CAPSULE, fromto=[*start, *end],
                          size=[radius, 0.0, 0.0], rgba=list(rgba), **common)  # fmt: skip
            names.append(name)

        if segment == "legs":
            for i, y in enumerate((dims.hip_half_width, -dims.hip_half_width)):
                capsule(f"surgeon_leg{i}", (0, y, dims.leg_radius), (0, y, dims.leg_length - 0.05),
                        dims.leg_radius, SCRUBS_RGBA)  # fmt: skip
        elif segment == "torso":
            capsule("surgeon_torso_geom", (0, 0, 0.1), (0, 0, dims.torso_length - 0.05), dims.torso_radius,
                    SCRUBS_RGBA)  # fmt: skip
            head_z = dims.shoulder_height - dims.leg_length + 0.17
            body.add_geom(name="surgeon_head", type=mujoco.mjtGeom.mjGEOM_SPHERE, pos=[0, 0, head_z],
                          size=[dims.head_radius, 0, 0], rgba=list(SKIN_RGBA), **common)  # fmt: skip
            body.add_geom(name="surgeon_cap", type=mujoco.mjtGeom.mjGEOM_ELLIPSOID,
                          pos=[-0.01, 0, head_z + 0.05], size=[0.115, 0.115, 0.07], rgba=list(SCRUBS_RGBA),
                          contype=0, conaffinity=0)  # fmt: skip
            names.append("surgeon_head")
        elif segment.endswith("hand"):
            side = segment.split("_")[0]
            hx, hy, hz = dims.hand_half
            body.add_geom(name=f"surgeon_{side}_palm", type=mujoco.mjtGeom.mjGEOM_BOX, pos=[0, 0, -hz],
                          size=[hx, hy, hz], rgba=list(GLOVE_RGBA), **common)  # fmt: skip
            names.append(f"surgeon_{side}_palm")
            # Curled fingertips: a lip across the end of the palm that keeps a handed object on it.
            capsule(f"surgeon_{side}_fingers", (hx + 0.008, -hy, -2 * hz), (hx + 0.008, hy, -2 * hz), 0.012,
                    GLOVE_RGBA)  # fmt: skip
            hand_geoms[side] = tuple(names)
            site = f"surgeon_{side}_palm_site"
            body.add_site(name=site, pos=_palm_center_local(dims).tolist(), size=[0.01, 0, 0])
            sites[side] = site
        else:
            end = dims.upper_arm if segment.endswith("upper_arm") else forearm_capsule_end(dims)
            capsule(f"surgeon_{segment}_geom", (0, 0, 0), (0, 0, -end), dims.arm_radius, SCRUBS_RGBA)
        geoms += names
    return SurgeonInfo(
        bodies=tuple(f"surgeon_{s}" for s in _SEGMENTS), geoms=tuple(geoms), hand_geoms=hand_geoms,
        palm_sites=sites,
    )  # fmt: skip


@dataclass(frozen=True)
class Keyframe:
    """Reach ``pose`` at time ``t`` (s); between keyframes the pose moves along a smoothstep."""

    t: float
    pose: SurgeonPose
    phase: str


class SurgeonScript:
    """A timeline of keyframes; :meth:`pose_at` interpolates, :meth:`phase_at` names the activity.

    While the phase is ``"working"`` the hands add a small periodic motion (suturing-like, 3 cm at
    0.8 Hz) so that the scene is never static, as in a real procedure.
    """

    def __init__(self, keyframes: Sequence[Keyframe]) -> None:
        if not keyframes:
            raise ConfigError("surgeon.script", keyframes, "at least one keyframe")
        times = [k.t for k in keyframes]
        if any(b < a for a, b in itertools.pairwise(times)):
            raise ConfigError("surgeon.script", times, "keyframe times in increasing order")
        self.keyframes = tuple(keyframes)
        self._times = np.array(times)
        self._values = np.stack([k.pose.as_array() for k in keyframes])

    @property
    def duration(self) -> float:
        return float(self._times[-1])

    def _index(self, t: float) -> int:
        return int(np.searchsorted(self._times, t, side="right"))

    def phase_at(self, t: float) -> str:
        i = self._index(t)
        return self.keyframes[min(i, len(self.keyframes) - 1)].phase if i > 0 else self.keyframes[0].phase

    def pose_at(self, t: float) -> SurgeonPose:
        i = self._index(t)
        if i == 0:
            values = self._values[0]
        elif i >= len(self._times):
            values = self._values[-1]
        else:
            t0, t1 = self._times[i - 1], self._times[i]
            u = (t - t0) / (t1 - t0)
            s = u * u * (3.0 - 2.0 * u)
            values = (1.0 - s) * self._values[i - 1] + s * self._values[i]
        pose = SurgeonPose.from_array(values)
        if self.phase_at(t) == "working":
            wobble = 0.08 * math.sin(2.0 * math.pi * 0.8 * t)
            pose = replace(
                pose,
                right=replace(pose.right, elbow=pose.right.elbow + wobble),
                left=replace(pose.left, elbow=pose.left.elbow - wobble),
            )
        return pose


def working_script(duration: float = 1e6, base: SurgeonPose = WORKING) -> SurgeonScript:
    """Working at the table for ``duration`` s."""
    return SurgeonScript([Keyframe(0.0, base, "working"), Keyframe(duration, base, "working")])


HANDS: tuple[int, ...] = (1, 2)  # how many hands receive an object


def receiving_pose(turned: SurgeonPose, hands: int = 1) -> SurgeonPose:
    """``turned`` with the receiving arm(s) held out palm-up: the right arm (``hands=1``), or both, side
    by side (``hands=2``, :data:`RECEIVING_ARM_TWO_HAND`)."""
    if hands not in HANDS:
        raise ConfigError("surgeon.hands", hands, f"one of {list(HANDS)}")
    if hands == 1:
        return turned.with_arm("right", RECEIVING_ARM)
    return replace(turned, left=_mirror(RECEIVING_ARM_TWO_HAND), right=RECEIVING_ARM_TWO_HAND)


def handover_script(
    turn: float,
    start: float = 0.5,
    turn_time: float = 1.2,
    hold: float = 1e6,
    base: SurgeonPose = WORKING,
    hands: int = 1,
) -> SurgeonScript:
    """Work until ``start``, turn by ``turn`` rad and extend the right hand palm-up (``hands=2``: both
    hands, side by side), then hold."""
    turned = SurgeonPose(turn, left=base.left, right=base.right)
    receiving = receiving_pose(turned, hands)
    return SurgeonScript([
        Keyframe(0.0, base, "working"),
        Keyframe(start, base, "working"),
        Keyframe(start + turn_time, turned, "turning_to_handover"),
        Keyframe(start + turn_time + 0.8, receiving, "extending_hand"),
        Keyframe(start + turn_time + 0.8 + hold, receiving, "receiving"),
    ])  # fmt: skip


UNEXPECTED_MOTIONS: tuple[str, ...] = ("reach_into_path", "sudden_arm_motion")


def unexpected_script(
    kind: str, start: float = 1.0, turn: float = 0.0, base: SurgeonPose = WORKING
) -> SurgeonScript:
    """Scripted motions for safety tests.

    ``reach_into_path``: the surgeon turns by ``turn`` and sweeps the right arm out sideways at
    shoulder height over 0.6 s, holds it 1.5 s, and returns. ``sudden_arm_motion``: the right arm
    snaps up overhead in 0.25 s and back down in 0.35 s (a startle).
    """
    if kind == "reach_into_path":
        out = SurgeonPose(turn, left=base.left, right=REACHING_ARM)
        frames = [(start, base), (start + 0.6, out), (start + 2.1, out), (start + 2.9, base)]
    elif kind == "sudden_arm_motion":
        up = base.with_arm("right", ARM_RAISED)
        frames = [(start, base), (start + 0.25, up), (start + 0.6, base)]
    else:
        raise ConfigError("surgeon.motion", kind, f"one of {list(UNEXPECTED_MOTIONS)}")
    keys = [Keyframe(0.0, base, "working")]
    keys += [Keyframe(t, p, kind if i else "working") for i, (t, p) in enumerate(frames)]
    keys.append(Keyframe(frames[-1][0] + 1e6, base, "working"))
    return SurgeonScript(keys)


def workflow_script(
    procedure: dict,
    rng: np.random.Generator,
    turn: float,
    handover_hold: float = 6.0,
    base: SurgeonPose = WORKING,
) -> SurgeonScript:
    """The surgeon's animation for one procedure of ``procedures.yaml``: each stage is worked for a
    duration drawn from its ``duration_s``; then, for each of the stage's ``handover`` needs (gated by
    the stage's completion), the surgeon turns to the handover zone and holds the hand out for
    ``handover_hold`` s before going back to work (the runtime will later tie these to the robot's
    actual arrival). ``base`` is the working posture."""
    keys = [Keyframe(0.0, base, "working")]
    t = 0.0
    turned = SurgeonPose(turn, left=base.left, right=base.right)
    receiving = turned.with_arm("right", RECEIVING_ARM)
    for stage in procedure["stages"]:
        low, high = stage["duration_s"]
        t += float(rng.uniform(low, high))
        keys.append(Keyframe(t, base, "working"))
        for need in stage.get("needs", []):
            if need.get("mode") != "handover":
                continue
            keys += [
                Keyframe(t + 1.2, turned, "turning_to_handover"),
                Keyframe(t + 2.0, receiving, "extending_hand"),
                Keyframe(t + 2.0 + handover_hold, receiving, "receiving"),
                Keyframe(t + 3.2 + handover_hold, base, "working"),
            ]
            t += 3.2 + handover_hold
    return SurgeonScript(keys)


class Surgeon:
    """The surgeon of one compiled model: writes poses, reads hands, contacts and regions.

    Args:
        model: the compiled scene.
        info: the names :func:`add_surgeon` returned.
        cfg: placement and dimensions.
        table: the operating table (Ω_op covers its footprint).
    """

    def __init__(
        self, model: mujoco.MjModel, info: SurgeonInfo, cfg: SurgeonConfig, table: TableConfig
    ) -> None:
        self.model = model
        self.info = info
        self.cfg = cfg
        self._mocap = np.array([model.body_mocapid[model.body(b).id] for b in info.bodies])
        # Geoms whose segment stretches with stature (all but the hands) and their compiled nominal shape.
        bodies = [model.body(b).id for b in info.bodies if not b.endswith("hand")]
        self._stretch = np.flatnonzero(np.isin(model.geom_bodyid, bodies))
        self._on_legs = model.geom_bodyid[self._stretch] == model.body(info.bodies[0]).id  # "legs" first
        self._nominal = {
            "pos": model.geom_pos[self._stretch].copy(), "size": model.geom_size[self._stretch].copy(),
            "rbound": model.geom_rbound[self._stretch].copy(), "aabb": model.geom_aabb[self._stretch].copy(),
        }  # fmt: skip
        self.set_placement(table, cfg.height_offset)
        self._geom_ids = np.array([model.geom(g).id for g in info.geoms])
        self._hand_geom_ids = {
            s: np.array([model.geom(g).id for g in gs]) for s, gs in info.hand_geoms.items()
        }

    def set_placement(self, table: TableConfig, height_offset: float) -> None:
        """Re-derive where the surgeon stands (after the table moved) and their stature change (m):
        the body's capsules are stretched in the compiled model (no recompilation)."""
        self.table = table
        self.xy, self.facing = self.cfg.resolve(table)
        self.height_offset = height_offset
        self.dims = self.cfg.dims.scaled(height_offset)
        self._stretch_geoms((STATURE + height_offset) / STATURE)  # compiled at the nominal dimensions

    def _stretch_geoms(self, k: float) -> None:
        """Scale the segment geoms' offsets and capsule lengths by ``k`` from the compiled shape."""
        m, nominal, ids = self.model, self._nominal, self._stretch
        capsule = m.geom_type[ids] == mujoco.mjtGeom.mjGEOM_CAPSULE
        size = nominal["size"].copy()
        size[capsule, 1] *= k  # half length; radii unchanged
        pos = nominal["pos"] * k
        # Legs stretch upward from their lower end, so the feet stay on the floor.
        legs = self._on_legs
        pos[legs, 2] = nominal["pos"][legs, 2] - nominal["size"][legs, 1] + size[legs, 1]
        m.geom_pos[ids] = pos
        m.geom_size[ids] = size
        m.geom_rbound[ids] = np.where(capsule, size[:, 0] + size[:, 1], nominal["rbound"])
        aabb = nominal["aabb"].copy()  # geom frame: centre (3), half extents (3); a capsule lies along z
        aabb[capsule, 5] = size[capsule, 0] + size[capsule, 1]
        m.geom_aabb[ids] = aabb

    def segment_poses(self, pose: SurgeonPose) -> dict[str, SegmentPose]:
        return forward_kinematics(pose, self.xy, self.facing, self.dims)

    def apply(self, data: mujoco.MjData, pose: SurgeonPose) -> None:
        """Move the mocap segments to ``pose`` (takes effect at the next mj_forward/mj_step)."""
        quat = np.zeros(4)
        poses = self.segment_poses(pose)
        for segment, mocap in zip(_SEGMENTS, self._mocap, strict=True):
            data.mocap_pos[mocap] = poses[segment].pos
            mujoco.mju_mat2Quat(quat, poses[segment].rot.reshape(-1))
            data.mocap_quat[mocap] = quat

    def palm_pose(self, pose: SurgeonPose, side: str = "right") -> tuple[np.ndarray, np.ndarray]:
        """World position (m) of the palm surface centre and the palm normal (unit) for ``pose``."""
        hand = self.segment_poses(pose)[f"{side}_hand"]
        return hand.pos + hand.rot @ _palm_center_local(self.dims), hand.rot[:, 0].copy()

    def hand_poses(self, data: mujoco.MjData) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Current (position m, quaternion wxyz) of both palm sites, from ``data``."""
        out = {}
        for side, site in self.info.palm_sites.items():
            quat = np.zeros(4)
            mujoco.mju_mat2Quat(quat, data.site(site).xmat)
            out[side] = (data.site(site).xpos.copy(), quat)
        return out

    def protected_region(self) -> ProtectedRegion:
        """Ω_op: the operating table grown by ``omega_margin`` and a disc around the surgeon."""
        table = self.table.footprint(self.cfg.omega_margin)
        return ProtectedRegion((table, Disc(np.asarray(self.xy), self.cfg.omega_radius)))

    def handover_zone(self, hands: int = 1) -> HandoverZone:
        """The box around the receiving palm (the surgeon turned by ``handover_turn``, right hand out;
        ``hands=2``: around the midpoint of both palms held out side by side), and the corridor from
        the zone's robot side to the surgeon's body (``hands=2``: ``two_hand_corridor_width`` wide, for
        the robot's two hands at the object's ends)."""
        receiving = receiving_pose(SurgeonPose(self.cfg.handover_turn, WORKING.left, WORKING.right), hands)
        if hands == 1:
            palm, _ = self.palm_pose(receiving)
        else:
            palm = np.mean([self.palm_pose(receiving, side)[0] for side in SIDES], axis=0)
        width = self.cfg.corridor_width if hands == 1 else self.cfg.two_hand_corridor_width
        heading = self.facing + self.cfg.handover_turn
        direction = np.array([math.cos(heading), math.sin(heading)])
        # Corridor: from the surgeon's disc edge side of the body out past the zone, along the heading.
        near = self.xy + direction * 0.15
        far = palm[:2] + direction * 0.6
        center = (near + far) / 2.0
        half_len = float(np.linalg.norm(far - near) / 2.0)
        corridor = OrientedBox(center, np.array([half_len, width / 2.0]), heading)
        return HandoverZone(tuple(palm), tuple(self.cfg.zone_half_extents), heading, corridor)

    def contact_force(self, data: mujoco.MjData, other_geoms: np.ndarray) -> float:
        """Total normal contact force (N) between the surgeon and the geoms ``other_geoms`` (ids)."""
        return contact_normal_force(self.model, data, self._geom_ids, other_geoms)

    def hand_contact(self, data: mujoco.MjData, geoms: np.ndarray, side: str = "right") -> bool:
        """Whether any geom of ``geoms`` (ids) touches the surgeon's ``side`` hand."""
        return touching(data, self._hand_geom_ids[side], geoms)
