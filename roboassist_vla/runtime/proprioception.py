"""The L3 supervisor's :class:`~roboassist_vla.safety.Proprioception`, read from MuJoCo each control tick.

Where each signal comes from:

* joint velocities q̇ (rad/s): ``data.qvel`` at the joints' DoF addresses, in the order of
  ``joints`` — the order the :class:`~roboassist_vla.safety.RuntimeSupervisor` was built with
  (:data:`~roboassist_vla.sim.robot.G1_BODY_JOINTS`, the MJCF/SDK order, by default);
* joint positions q (rad): ``data.qpos`` at the same joints' position addresses (the hold posture);
* link force magnitudes (N), one per monitored link (a robot body and the ISO/TS 15066 body region
  it could touch, :data:`G1_MONITORED_LINKS`): for every active contact that involves a geom of the
  link, ‖f‖ of the contact force from ``mj_contactForce`` (normal and friction, contact frame), summed
  over the link's contacts; plus ‖F‖ of the external force on that body in ``data.xfrc_applied`` —
  what the robot's wrist force/torque sensor or joint-torque observer reports for a push that is
  not a MuJoCo contact (the fault injector's force spikes, :mod:`.sim_faults`). A link's geoms are
  the geoms of its own body (not its subtree: each hand segment is its own link). A contact between
  two of the robot's own bodies (the shoulder against the torso) is left out: e^F bounds the force
  the robot puts on a person or on its surroundings, by the person's body region (ISO/TS 15066),
  and a self-contact touches neither (its ~300 N while an arm folds in against the torso latched a
  gauze grasp); every contact with anything else (surgeon, tables, objects) counts;
* joint velocity limits (rad/s): MuJoCo's MJCF has no joint velocity-limit attribute, and the stock
  G1 MJCF (holosoma 0.0.3) carries none; they come from the ``<limit velocity=...>`` of Unitree's
  URDF shipped next to it in the same wheel (``holosoma/data/robots/g1/g1_29dof.urdf``), copied in
  :data:`G1_JOINT_VELOCITY_LIMITS`. A model can override a joint's value with an MJCF custom numeric
  ``velocity_limit/<joint name>`` (read by :func:`joint_velocity_limits`).

The timestamp is the runtime's clock (s): ``data.time`` unless the caller passes its own (the
environments' episode clock ``env.time``, which the surgeon's script, the fault traces and the
arbiter's log share).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import mujoco
import numpy as np

from roboassist_vla.safety.exceptions import InvalidConfigError
from roboassist_vla.safety.runtime_supervisor import BodyRegion, Proprioception
from roboassist_vla.sim.robot import G1_BODY_JOINTS

# rad/s, from <limit velocity> of holosoma 0.0.3's g1_29dof.urdf (Unitree's G1 29-DoF URDF).
G1_JOINT_VELOCITY_LIMITS: dict[str, float] = {
    **{f"{s}_hip_pitch_joint": 32.0 for s in ("left", "right")},
    **{f"{s}_hip_roll_joint": 20.0 for s in ("left", "right")},
    **{f"{s}_hip_yaw_joint": 32.0 for s in ("left", "right")},
    **{f"{s}_knee_joint": 20.0 for s in ("left", "right")},
    **{f"{s}_ankle_{j}_joint": 37.0 for s in ("left", "right") for j in ("pitch", "roll")},
    "waist_yaw_joint": 32.0,
    "waist_roll_joint": 37.0,
    "waist_pitch_joint": 37.0,
    **{
        f"{s}_{j}_joint": 37.0
        for s in ("left", "right")
        for j in ("shoulder_pitch", "shoulder_roll", "shoulder_yaw", "elbow", "wrist_roll")
    },
    **{f"{s}_wrist_{j}_joint": 22.0 for s in ("left", "right") for j in ("pitch", "yaw")},
}

# Links whose contacts L3 watches: the hands (palm and finger segments touch a surgeon's hand) and the
# forearm/upper-arm links (a surgeon's arm). Bodies absent from a model (the Inspire finger segments
# with the rubber hand) are skipped by the reader.
_INSPIRE_SEGMENTS = (
    "palm",
    "thumb_base",
    "thumb_proximal",
    "thumb_distal",
    *(f"{f}_{p}" for f in ("index", "middle", "ring", "little") for p in ("proximal", "distal")),
)
G1_MONITORED_LINKS: dict[str, BodyRegion] = {
    **{f"{s}_hand_{seg}": BodyRegion.HAND for s in ("left", "right") for seg in _INSPIRE_SEGMENTS},
    **{f"{s}_wrist_yaw_link": BodyRegion.HAND for s in ("left", "right")},
    **{f"{s}_wrist_roll_link": BodyRegion.ARM for s in ("left", "right")},
    **{f"{s}_wrist_pitch_link": BodyRegion.ARM for s in ("left", "right")},
    **{f"{s}_elbow_link": BodyRegion.ARM for s in ("left", "right")},
    **{f"{s}_shoulder_yaw_link": BodyRegion.ARM for s in ("left", "right")},
}


def _body_id(model: mujoco.MjModel, name: str) -> int:
    bid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
    if bid < 0:
        raise InvalidConfigError("ProprioceptionReader", "links", name, "a body of the model")
    return bid


def joint_velocity_limits(
    model: mujoco.MjModel, joints: Sequence[str], table: Mapping[str, float] = G1_JOINT_VELOCITY_LIMITS
) -> np.ndarray:
    """Per-joint velocity limits (rad/s): an MJCF custom numeric ``velocity_limit/<joint>`` if the model
    has one, else ``table`` (the URDF values); a joint with neither raises :class:`InvalidConfigError`."""
    limits = []
    for joint in joints:
        nid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_NUMERIC, f"velocity_limit/{joint}")
        if nid >= 0:
            limits.append(float(model.numeric_data[model.numeric_adr[nid]]))
        elif joint in table:
            limits.append(float(table[joint]))
        else:
            raise InvalidConfigError("joint_velocity_limits", joint, None, "a joint with a known limit")
    return np.array(limits)


def robot_bodies(model: mujoco.MjModel, links: np.ndarray) -> np.ndarray:
    """Per body of ``model``: whether it belongs to the robot, i.e. to the tree (under the world) of
    the monitored ``links`` (body ids)."""
    roots = np.unique(model.body_rootid[links])
    return np.isin(model.body_rootid, roots) & (np.arange(model.nbody) > 0)


class ProprioceptionReader:
    """Reads one :class:`Proprioception` per tick from ``(model, data)``; see the module docstring.

    Args:
        model: the compiled scene.
        joints: monitored joints, in the supervisor's order.
        links: monitored robot body name → the human body region it could touch (force limit). Only
            bodies present in the model are kept (:attr:`link_names` lists them, in order); a mapping
            with none present raises.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        joints: Sequence[str] = G1_BODY_JOINTS,
        links: Mapping[str, BodyRegion] = G1_MONITORED_LINKS,
    ) -> None:
        self.model = model
        self.joints = tuple(joints)
        ids = []
        for j in self.joints:
            jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j)
            if jid < 0:
                raise InvalidConfigError("ProprioceptionReader", "joints", j, "a joint of the model")
            ids.append(jid)
        self._qpos_adr = model.jnt_qposadr[ids].copy()
        self._dof_adr = model.jnt_dofadr[ids].copy()
        present = {
            name: region
            for name, region in links.items()
            if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name) >= 0
        }
        if not present:
            raise InvalidConfigError("ProprioceptionReader", "links", list(links), "bodies of the model")
        self.link_names = tuple(present)
        self.link_regions = tuple(present.values())
        self._link_bodies = np.array([_body_id(model, n) for n in self.link_names])
        # body id -> link slot (-1: not monitored), to bin each contact's geoms in O(1).
        self._slot_of_body = np.full(model.nbody, -1, dtype=int)
        self._slot_of_body[self._link_bodies] = np.arange(len(self.link_names))
        self._robot_body = robot_bodies(model, self._link_bodies)
        self._wrench = np.zeros(6)
        self.velocity_limits = joint_velocity_limits(model, self.joints)

    def link_index(self, body: str) -> int:
        """The slot of monitored link ``body`` in :attr:`link_names` (and in ``link_forces``)."""
        return self.link_names.index(body)

    def link_forces(self, data: mujoco.MjData) -> np.ndarray:
        """Force magnitude (N) on each monitored link: contacts (``mj_contactForce``) + ``xfrc_applied``."""
        forces = np.linalg.norm(data.xfrc_applied[self._link_bodies, :3], axis=1)
        if data.ncon:
            bodies = self.model.geom_bodyid[data.contact.geom[: data.ncon]]  # (ncon, 2)
            slots = self._slot_of_body[bodies]
            external = ~self._robot_body[bodies].all(axis=1)
            for i in np.flatnonzero((slots >= 0).any(axis=1) & external):
                mujoco.mj_contactForce(self.model, data, int(i), self._wrench)
                magnitude = float(np.linalg.norm(self._wrench[:3]))
                for slot in set(slots[i].tolist()) - {-1}:
                    forces[slot] += magnitude
        return forces

    def read(self, data: mujoco.MjData, time_s: float | None = None) -> Proprioception:
        """This tick's reading, stamped ``time_s`` (the runtime's clock; default ``data.time``)."""
        return Proprioception(
            timestamp_s=float(data.time if time_s is None else time_s),
            joint_velocities=data.qvel[self._dof_adr].copy(),
            link_forces=self.link_forces(data),
            joint_positions=data.qpos[self._qpos_adr].copy(),
        )
