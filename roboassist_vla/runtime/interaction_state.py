"""Privileged :class:`~roboassist_vla.safety.InteractionState` from the simulator (geometric L2 monitor).

Parts, world frame (m), each a capsule:

* surgeon, from the compiled geoms of :func:`~roboassist_vla.sim.scene.surgeon.add_surgeon`: capsule
  geoms as they are, the head sphere as a zero-length capsule, a palm box as a capsule along its long
  (local z) axis with the box's larger cross half-size as radius. Kinds: the receiving side's hand
  *and* forearm are :attr:`~roboassist_vla.safety.PartKind.SURGEON_RECEIVING` (the handover target:
  the robot's hand must come within centimetres of its wrist), the other hand is ``SURGEON_HAND``,
  everything else (the non-receiving forearm included) is ``SURGEON_BODY``.
* robot, from body frames of the G1: upper arm (shoulder-pitch → elbow body origins, r 0.05), forearm
  (elbow → wrist-yaw, r 0.04) as ``ROBOT_ARM``, hand (wrist-yaw → the hand's grasp site, r 0.05) and
  one capsule per finger (from its proximal collision capsule's palm end to its distal capsule's tip,
  the fingers' own radius) as ``ROBOT_HAND``, for the sides asked. The fingers are parts of their
  own because the wrist → grasp-site capsule leaves an open hand's finger tips out by up to 6.8 cm.

Velocities (m/s) are finite differences of each capsule's midpoint between consecutive calls (the
surgeon is kinematic, mocap bodies have no joint velocity); the first call reports zero.
"""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np

from roboassist_vla.safety.geometry import Capsule
from roboassist_vla.safety.interaction_monitor import BodyPart, InteractionState, PartKind
from roboassist_vla.sim.scene.surgeon import SurgeonInfo

_FINGERS = (("thumb", "metacarpal"), ("index", "proximal"), ("middle", "proximal"), ("ring", "proximal"),
            ("little", "proximal"))  # fmt: skip
_ROBOT_SEGMENTS = (
    ("upper_arm", "{s}_shoulder_pitch_link", "{s}_elbow_link", 0.05, PartKind.ROBOT_ARM),
    ("forearm", "{s}_elbow_link", "{s}_wrist_yaw_link", 0.04, PartKind.ROBOT_ARM),
)


def _surgeon_kind(body: str, receiving_side: str) -> PartKind:
    if body in (f"surgeon_{receiving_side}_hand", f"surgeon_{receiving_side}_forearm"):
        return PartKind.SURGEON_RECEIVING
    return PartKind.SURGEON_HAND if body.endswith("_hand") else PartKind.SURGEON_BODY


class InteractionStateReader:
    """Builds one :class:`InteractionState` per call from ``data`` (see the module docstring)."""

    def __init__(
        self,
        model: mujoco.MjModel,
        surgeon: SurgeonInfo,
        receiving_side: str = "right",
        robot_sides: Sequence[str] = ("right",),
    ) -> None:
        self.model = model
        self._surgeon: list[tuple[str, int, PartKind]] = []
        for geom in surgeon.geoms:
            gid = model.geom(geom).id
            body = model.body(model.geom_bodyid[gid]).name
            self._surgeon.append((geom, gid, _surgeon_kind(body, receiving_side)))
        self._robot: list[tuple[str, int, int, float, PartKind, bool]] = []
        self._fingers: list[tuple[str, int, int, int]] = []  # name, palm site, first and distal geom
        for side in robot_sides:
            for name, a, b, r, kind in _ROBOT_SEGMENTS:
                self._robot.append(
                    (f"robot_{side}_{name}", model.body(a.format(s=side)).id, model.body(b.format(s=side)).id,
                     r, kind, False)
                )  # fmt: skip
            self._robot.append(
                (f"robot_{side}_hand", model.body(f"{side}_wrist_yaw_link").id,
                 model.site(f"{side}_hand_grasp_site").id, 0.05, PartKind.ROBOT_HAND, True)
            )  # fmt: skip
            for finger, first in _FINGERS:
                ids = (
                    model.geom(f"{side}_hand_{finger}_{first}_geom").id,
                    model.geom(f"{side}_hand_{finger}_distal_geom").id,
                )
                self._fingers.append(
                    (f"robot_{side}_{finger}", model.site(f"{side}_hand_grasp_site").id, *ids)
                )
        self._last_time: float | None = None
        self._last_mid: dict[str, np.ndarray] = {}

    def reset(self) -> None:
        self._last_time, self._last_mid = None, {}

    def _surgeon_capsule(self, data: mujoco.MjData, gid: int) -> Capsule:
        m = self.model
        pos, rot, size = data.geom_xpos[gid], data.geom_xmat[gid].reshape(3, 3), m.geom_size[gid]
        kind = m.geom_type[gid]
        if kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
            return Capsule(pos - rot[:, 2] * size[1], pos + rot[:, 2] * size[1], size[0])
        if kind == mujoco.mjtGeom.mjGEOM_BOX:
            half = max(size[2] - max(size[0], size[1]), 0.0)
            return Capsule(pos - rot[:, 2] * half, pos + rot[:, 2] * half, max(size[0], size[1]))
        return Capsule(pos.copy(), pos.copy(), float(size[0]))  # sphere (head)

    def _velocity(self, name: str, mid: np.ndarray, now: float) -> np.ndarray:
        last = self._last_mid.get(name)
        dt = None if self._last_time is None else now - self._last_time
        self._last_mid[name] = mid
        if last is None or dt is None or dt <= 0.0:
            return np.zeros(3)
        return (mid - last) / dt

    def read(self, data: mujoco.MjData, time_s: float | None = None) -> InteractionState:
        """The snapshot of ``data``, stamped ``time_s`` (the runtime's clock; default ``data.time``)."""
        now = float(data.time if time_s is None else time_s)
        surgeon = []
        for name, gid, kind in self._surgeon:
            cap = self._surgeon_capsule(data, gid)
            surgeon.append(BodyPart(name, kind, cap, self._velocity(name, (cap.a + cap.b) / 2, now)))
        robot = []
        for name, a, b, r, kind, b_is_site in self._robot:
            end = data.site_xpos[b] if b_is_site else data.xpos[b]
            cap = Capsule(data.xpos[a].copy(), end.copy(), r)
            robot.append(BodyPart(name, kind, cap, self._velocity(name, (cap.a + cap.b) / 2, now)))
        for name, site, first, distal in self._fingers:
            cap = self._finger_capsule(data, site, first, distal)
            robot.append(
                BodyPart(name, PartKind.ROBOT_HAND, cap, self._velocity(name, (cap.a + cap.b) / 2, now))
            )
        self._last_time = now
        return InteractionState(now, tuple(surgeon), tuple(robot))

    def _axis_ends(self, data: mujoco.MjData, gid: int) -> tuple[np.ndarray, np.ndarray]:
        half = data.geom_xmat[gid].reshape(3, 3)[:, 2] * self.model.geom_size[gid][1]
        return data.geom_xpos[gid] - half, data.geom_xpos[gid] + half

    def _finger_capsule(self, data: mujoco.MjData, site: int, first: int, distal: int) -> Capsule:
        """One finger: from the end of its first capsule nearer the palm to the end of its distal
        capsule farther from it; the larger of the two radii."""
        palm = data.site_xpos[site]
        ends = self._axis_ends(data, first)
        root = min(ends, key=lambda p: float(np.linalg.norm(p - palm)))
        tip = max(self._axis_ends(data, distal), key=lambda p: float(np.linalg.norm(p - palm)))
        radius = float(max(self.model.geom_size[first][0], self.model.geom_size[distal][0]))
        return Capsule(root.copy(), tip.copy(), radius)
