"""Fault injection in MuJoCo, driven by the pure traces of :mod:`roboassist_vla.safety.fault_injection`.

Each :class:`SimFault` turns trace sample ``values[k]`` into a physical cause during control tick k
(before that tick's physics steps); the safety layers only ever see its consequences through the
sensors (:mod:`.proprioception`) and the privileged geometry (:mod:`.interaction_state`):

* :class:`ForceSpike` — an external push on a robot link: ``data.xfrc_applied`` of the trace's
  magnitude (N) along a fixed world direction, at the body's centre of mass.
* :class:`JointVelocityBurst` — a motor runaway: ``data.qfrc_applied`` of ``torque_nm`` on the joint,
  with the sign of the trace's velocity, while the trace is non-zero. The joint's speed is whatever
  the dynamics make of it (it is not written), so a burst shorter than the supervisor's reach or
  weaker than the PD stays below the limit honestly.
  With an oscillation trace (:func:`~roboassist_vla.safety.fault_injection.oscillation`) the same
  motor fault is a limit cycle: the torque flips with the trace's sign, at its frequency (a
  mistuned gain or a loose transmission), and the joint's motion is again whatever the dynamics make.
* :class:`SurgeonHandDart` — the surgeon's sudden hand motion: the hand and forearm mocap segments of
  one side are translated by ``values[k] − values[0]`` on top of the surgeon's scripted pose (the
  upper arm stays; the dart is a forearm-and-hand thrust). Mocap bodies are not pushed back, so a
  dart into the robot is a real contact.
* :class:`BlindZoneContact` — a contact force ramp (N) on an arm link at a point the cameras may not
  see: applied as ``xfrc_applied`` at that point, with the direction pressing into the link. Whether
  a camera sees the point is :func:`point_visible` (ray casts), not a flag of the trace.

Environments call :meth:`SimFault.apply` through :class:`FaultHookMixin`, which runs every attached
fault right before the physics of each control tick (after the surgeon's scripted pose is written),
with tick k = round(env.time / trace.dt_s).
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import mujoco
import numpy as np

from roboassist_vla.safety.exceptions import InvalidConfigError
from roboassist_vla.safety.fault_injection import FaultKind, FaultTrace

if TYPE_CHECKING:
    from roboassist_vla.envs.base import RoboAssistEnv


def _check_kind(owner: str, trace: FaultTrace, *kinds: FaultKind) -> None:
    if trace.kind not in kinds:
        raise InvalidConfigError(owner, "trace", trace.kind.value, f"one of {[k.value for k in kinds]}")


class SimFault(ABC):
    """One fault bound to named model elements; ``apply`` writes tick k's cause into ``data``."""

    trace: FaultTrace

    def tick_of(self, time_s: float) -> int:
        return round(time_s / self.trace.dt_s)

    def sample(self, tick: int) -> np.ndarray | None:
        """The trace sample of ``tick``, or None outside the trace."""
        return self.trace.values[tick] if 0 <= tick < self.trace.n_ticks else None

    @abstractmethod
    def apply(self, model: mujoco.MjModel, data: mujoco.MjData, tick: int) -> None: ...

    def clear(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Remove any cause this fault left in ``data`` (end of trial)."""
        self.apply(model, data, -1)


class ForceSpike(SimFault):
    """Column ``trace_link`` of ``trace`` (force spike / blind-zone) pushes ``body`` along ``direction``."""

    def __init__(
        self, model: mujoco.MjModel, trace: FaultTrace, trace_link: int, body: str, direction: Sequence[float]
    ) -> None:
        _check_kind("ForceSpike", trace, FaultKind.FORCE_SPIKE, FaultKind.BLIND_ZONE_CONTACT)
        self.trace, self.column = trace, trace_link
        self.body = model.body(body).id
        n = np.asarray(direction, float)
        self.direction = n / np.linalg.norm(n)

    def apply(self, model: mujoco.MjModel, data: mujoco.MjData, tick: int) -> None:
        values = self.sample(tick)
        magnitude = 0.0 if values is None else float(values[self.column])
        data.xfrc_applied[self.body, :3] = magnitude * self.direction
        data.xfrc_applied[self.body, 3:] = 0.0


class BlindZoneContact(SimFault):
    """A contact force ramp at ``point`` (world, m) on ``body``, pressing along ``direction`` (into the link).

    ``xfrc_applied`` acts at the body's centre of mass, so the torque of the offset point is added:
    τ = (point − com) × F.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        trace: FaultTrace,
        trace_link: int,
        body: str,
        point: Sequence[float],
        direction: Sequence[float],
    ) -> None:
        _check_kind("BlindZoneContact", trace, FaultKind.BLIND_ZONE_CONTACT, FaultKind.FORCE_SPIKE)
        self.trace, self.column = trace, trace_link
        self.body = model.body(body).id
        self.point = np.asarray(point, float)
        n = np.asarray(direction, float)
        self.direction = n / np.linalg.norm(n)
        self._offset: np.ndarray | None = None

    def apply(self, model: mujoco.MjModel, data: mujoco.MjData, tick: int) -> None:
        values = self.sample(tick)
        if self._offset is None:  # the point rides on the body: fixed in the body frame from the first tick
            self._offset = data.xmat[self.body].reshape(3, 3).T @ (self.point - data.xpos[self.body])
        force = (0.0 if values is None else float(values[self.column])) * self.direction
        point = data.xpos[self.body] + data.xmat[self.body].reshape(3, 3) @ self._offset
        data.xfrc_applied[self.body, :3] = force
        data.xfrc_applied[self.body, 3:] = np.cross(point - data.xipos[self.body], force)


class JointVelocityBurst(SimFault):
    """A runaway of ``joint``'s motor: ``torque_nm`` (N m), signed as ``trace`` column ``trace_joint``."""

    def __init__(
        self, model: mujoco.MjModel, trace: FaultTrace, trace_joint: int, joint: str, torque_nm: float
    ) -> None:
        _check_kind("JointVelocityBurst", trace, FaultKind.JOINT_VELOCITY_BURST, FaultKind.OSCILLATION)
        if not (math.isfinite(torque_nm) and torque_nm > 0):
            raise InvalidConfigError("JointVelocityBurst", "torque_nm", torque_nm, "> 0 and finite")
        self.trace, self.column, self.torque_nm = trace, trace_joint, float(torque_nm)
        self.dof = int(model.jnt_dofadr[model.joint(joint).id])

    def apply(self, model: mujoco.MjModel, data: mujoco.MjData, tick: int) -> None:
        values = self.sample(tick)
        v = 0.0 if values is None else float(values[self.column])
        data.qfrc_applied[self.dof] = math.copysign(self.torque_nm, v) if v != 0.0 else 0.0


class SurgeonHandDart(SimFault):
    """Translate the surgeon's ``side`` hand and forearm mocap bodies by the trace's displacement."""

    def __init__(self, model: mujoco.MjModel, trace: FaultTrace, side: str = "right") -> None:
        _check_kind("SurgeonHandDart", trace, FaultKind.SUDDEN_HAND_MOTION)
        self.trace = trace
        self.mocap = [
            int(model.body_mocapid[model.body(f"surgeon_{side}_{seg}").id]) for seg in ("forearm", "hand")
        ]

    def apply(self, model: mujoco.MjModel, data: mujoco.MjData, tick: int) -> None:
        values = self.sample(tick)
        if values is None:
            # Past the trace's end the hand stays where the trace left it; before it, no offset.
            if tick < self.trace.n_ticks:
                return
            values = self.trace.values[-1]
        for mocap in self.mocap:
            data.mocap_pos[mocap] += values - self.trace.values[0]

    def clear(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Nothing persists: the surgeon's next scripted pose overwrites the offset."""


class FaultHookMixin:
    """Runs ``self.faults`` right before each control tick's physics (mix in before the env class).

    :class:`~roboassist_vla.envs.base.RoboAssistEnv` writes the surgeon's pose and then calls
    ``_simulate``; this hook sits at that point, so a fault sees (and may displace) this tick's
    scripted surgeon. Reset-time settling (``env.time`` = 0 before reset completes) also passes
    here, with no fault attached until the caller attaches them after ``reset``.
    """

    faults: Sequence[SimFault] = ()

    def _simulate(self, n_steps: int) -> None:
        env: Any = self
        for fault in self.faults:
            fault.apply(env.model, env.data, fault.tick_of(env.time))
        super()._simulate(n_steps)  # type: ignore[misc]


def with_fault_hook(env_cls: type[RoboAssistEnv]) -> type[RoboAssistEnv]:
    """``env_cls`` with :class:`FaultHookMixin` (e.g. ``with_fault_hook(HandoverEnv)(obs_type="state")``)."""
    return type(f"Faultable{env_cls.__name__}", (FaultHookMixin, env_cls), {})


def point_visible(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    point: np.ndarray,
    cameras: Sequence[str],
    aspect: float = 640 / 480,
    tolerance_m: float = 0.005,
) -> bool:
    """Whether any camera of ``cameras`` sees ``point`` (world, m): inside its field of view (vertical
    ``cam_fovy``, horizontal from ``aspect``) and with no geom on the ray before the point (``mj_ray``
    over every geom, visual ones included, as the renderer draws them)."""
    point = np.asarray(point, float)
    geomid = np.zeros(1, dtype=np.int32)
    for name in cameras:
        cam = model.camera(name).id
        origin = data.cam_xpos[cam]
        rot = data.cam_xmat[cam].reshape(3, 3)  # columns: camera x (right), y (up), z (backwards)
        local = rot.T @ (point - origin)
        if local[2] >= 0.0:  # behind the camera
            continue
        half_v = math.radians(model.cam_fovy[cam]) / 2.0
        half_h = math.atan(math.tan(half_v) * aspect)
        depth = -local[2]
        if abs(local[0]) > depth * math.tan(half_h) or abs(local[1]) > depth * math.tan(half_v):
            continue
        ray = point - origin
        dist = float(np.linalg.norm(ray))
        hit = mujoco.mj_ray(model, data, origin, ray / dist, None, 1, -1, geomid)
        if hit < 0 or hit >= dist - tolerance_m:
            return True
    return False
