"""Privileged :class:`~roboassist_vla.safety.InteractionState` from the simulator (geometric L2 monitor).

Parts, world frame (m), each a capsule:

* surgeon, from the compiled geoms of :func:`~roboassist_vla.sim.scene.surgeon.add_surgeon`: capsule
  geoms as they are, the head sphere as a zero-length capsule, a palm box as a capsule along its long
  (local z) axis with the box's larger cross half-size as radius. Kinds: the receiving side's hand
  *and* forearm are :attr:`~roboassist_vla.safety.PartKind.SURGEON_HAND` (the receiving limb: the
  robot's hand must come within centimetres of its wrist, so a body-part clearance of 0.20 m there
  would forbid every handover), the other hand too; everything else is ``SURGEON_BODY``.
* robot, from body frames of the G1: upper arm (shoulder-pitch → elbow body origins, r 0.05), forearm
  (elbow → wrist-yaw, r 0.04) as ``ROBOT_ARM``, hand (wrist-yaw → the hand's grasp site, r 0.05) as
  ``ROBOT_HAND``, for the sides asked.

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

_ROBOT_SEGMENTS = (
    ("upper_arm", "{s}_shoulder_pitch_link", "{s}_elbow_link", 0.05, PartKind.ROBOT_ARM),
    ("forearm", "{s}_elbow_link", "{s}_wrist_yaw_link", 0.04, PartKind.ROBOT_ARM),
)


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
            hand = body.endswith("_hand") or body == f"surgeon_{receiving_side}_forearm"
            self._surgeon.append((geom, gid, PartKind.SURGEON_HAND if hand else PartKind.SURGEON_BODY))
        self._robot: list[tuple[str, int, int, float, PartKind, bool]] = []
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
        self._last_time = now
        return InteractionState(now, tuple(surgeon), tuple(robot))
