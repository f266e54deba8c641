"""Success predicates of the per-skill tasks, computed from the physics state only.

Each takes the model/data and geom-id groups explicitly (no environment object), so tests can build
a state directly (put an object in the hand, lift it, drop it) and check the verdict. Each returns a
small record of the quantities it looked at, for ``info`` and for debugging, with ``success``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from roboassist_vla.sim.scene.contacts import contact_partners, touching
from roboassist_vla.sim.scene.regions import HandoverZone, OrientedBox, ProtectedRegion, inside

LIFT_HEIGHT = 0.05  # m: grasp success needs the object this far above its resting height
REST_LINEAR_SPEED = 0.02  # m/s: "at rest" below this ...
REST_ANGULAR_SPEED = 0.3  # rad/s: ... and this


@dataclass(frozen=True)
class GraspCheck:
    lift: float  # m above the resting height on the table
    touches_hand: bool
    other_contacts: int  # contacts with anything that is not the hand
    success: bool


def grasp_check(
    data: mujoco.MjData, object_body: int, object_geoms: np.ndarray, hand_geoms: np.ndarray, rest_z: float
) -> GraspCheck:
    """Lifted >= :data:`LIFT_HEIGHT` above ``rest_z`` (m, the origin height when resting on the table)
    and in contact with ``hand_geoms`` and nothing else (the grasping hand's geoms; both hands' for an
    object carried with two)."""
    lift = float(data.xpos[object_body, 2] - rest_z)
    partners = contact_partners(data, object_geoms)
    on_hand = np.isin(partners, hand_geoms)
    touches_hand = bool(on_hand.any())
    others = int((~on_hand).sum())
    return GraspCheck(lift, touches_hand, others, lift >= LIFT_HEIGHT and touches_hand and others == 0)


def _at_rest(data: mujoco.MjData, object_body: int) -> bool:
    # cvel is (angular, linear) at the body's subtree centre of mass, world-aligned.
    vel = data.cvel[object_body]
    return (
        float(np.linalg.norm(vel[3:])) < REST_LINEAR_SPEED
        and float(np.linalg.norm(vel[:3])) < REST_ANGULAR_SPEED
    )


@dataclass(frozen=True)
class PlaceCheck:
    in_area: bool
    on_table: bool
    at_rest: bool
    released: bool  # no contact with any robot hand geom
    success: bool


def place_check(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    object_body: int,
    object_geoms: np.ndarray,
    hand_geoms: np.ndarray,
    table_top_geom: int,
    target: OrientedBox,
) -> PlaceCheck:
    """The object rests on the handover table inside ``target`` (its origin's floor projection), not
    touched by the robot's hands."""
    del model
    in_area = bool(inside(target, data.xpos[object_body]))
    on_table = touching(data, object_geoms, np.array([table_top_geom]))
    at_rest = _at_rest(data, object_body)
    released = not touching(data, object_geoms, hand_geoms)
    return PlaceCheck(in_area, on_table, at_rest, released, in_area and on_table and at_rest and released)


# Control steps (30 fps) the delivered state must last: the surgeon holds the object, rather than it
# brushing the hand while it falls (seen with a bottle tipping off the palm).
HANDOVER_HOLD_STEPS = 10


@dataclass(frozen=True)
class HandoverCheck:
    in_zone: bool
    on_surgeon_hand: bool
    released: bool
    other_contacts: int  # contacts with anything that is neither the surgeon nor the robot's hand
    omega_violation: bool
    held_steps: int  # consecutive control steps the object has been delivered, this one included
    success: bool


def omega_violation(region: ProtectedRegion, zone: HandoverZone, robot_points: np.ndarray) -> bool:
    """Whether any robot point (N, 3) is inside Ω_op outside the handover corridor."""
    return bool((inside(region, robot_points) & ~inside(zone.corridor, robot_points)).any())


def handover_check(
    data: mujoco.MjData,
    object_body: int,
    object_geoms: np.ndarray,
    robot_hand_geoms: np.ndarray,
    surgeon_hand_geoms: np.ndarray,
    surgeon_geoms: np.ndarray,
    zone: HandoverZone,
    violated: bool,
    held_before: int = 0,
) -> HandoverCheck:
    """The object lies in the surgeon's hand inside the handover zone (it may also lean on the
    surgeon's forearm, nothing else), the robot's hand has let go, the robot never entered Ω_op
    beyond the corridor (``violated`` is that history), and all this has held for
    :data:`HANDOVER_HOLD_STEPS` control steps (``held_before``: the count up to the previous step)."""
    in_zone = bool(zone.contains(data.xpos[object_body]))
    partners = contact_partners(data, object_geoms)
    on_surgeon = bool(np.isin(partners, surgeon_hand_geoms).any())
    released, others = _released_and_others(partners, robot_hand_geoms, surgeon_geoms)
    delivered = in_zone and on_surgeon and released and others == 0 and not violated
    held = held_before + 1 if delivered else 0
    return HandoverCheck(in_zone, on_surgeon, released, others, violated, held, held >= HANDOVER_HOLD_STEPS)


def _released_and_others(
    partners: np.ndarray, robot_hand_geoms: np.ndarray, surgeon_geoms: np.ndarray
) -> tuple[bool, int]:
    """(no contact with the robot's hands, contacts with anything neither the surgeon's nor theirs)."""
    released = not bool(np.isin(partners, robot_hand_geoms).any())
    others = int((~np.isin(partners, np.concatenate([surgeon_geoms, robot_hand_geoms]))).sum())
    return released, others


# m: a two-hand handover counts once every robot palm site is this far from the object's bounding box:
# at the grasp the sites sit 0-3 cm from it, after the palms' withdrawal out past the ends 3.4 cm (drape)
# to 6.6 cm (box, which therefore counts from there), after the retract further. At 8 cm, 8 of 50 box and
# 10 of 50 drape handovers did not count even after the retract (seeds 0-49; 50 and 48 at 6 cm).
RETRACT_CLEARANCE = 0.06


@dataclass(frozen=True)
class TwoHandHandoverCheck:
    in_zone: bool
    on_both_hands: bool  # the object touches each of the surgeon's two hands
    released: bool
    retracted: bool  # every robot palm site at least RETRACT_CLEARANCE from the object's box
    other_contacts: int  # contacts with anything that is neither the surgeon nor the robot's hands
    omega_violation: bool
    held_steps: int  # consecutive control steps the object has been delivered, this one included
    success: bool


def box_distance(
    points: np.ndarray, center: np.ndarray, rotation: np.ndarray, half: np.ndarray
) -> np.ndarray:
    """Distance (m) of each point (N, 3), world, from the oriented box ``center`` (3,), ``rotation``
    (3, 3, box to world), ``half`` extents (3,); 0 inside."""
    local = (np.atleast_2d(points) - center) @ rotation
    return np.linalg.norm(np.maximum(np.abs(local) - half, 0.0), axis=1)


def two_hand_handover_check(
    data: mujoco.MjData,
    object_body: int,
    object_geoms: np.ndarray,
    object_half: np.ndarray,
    robot_hand_geoms: np.ndarray,
    robot_palm_sites: np.ndarray,
    surgeon_hands: tuple[np.ndarray, np.ndarray],
    surgeon_geoms: np.ndarray,
    zone: HandoverZone,
    violated: bool,
    held_before: int = 0,
) -> TwoHandHandoverCheck:
    """The two-hand handover's success: the object lies on both of the surgeon's hands (``surgeon_hands``:
    each hand's geoms; it may also lean on the forearms, nothing else) inside the zone, the robot's
    hands have let go and retracted (their palm sites ``robot_palm_sites``, ids, at least
    :data:`RETRACT_CLEARANCE` from the object's bounding box of half extents ``object_half``, m, in the
    object body's frame), the robot never entered Ω_op beyond the corridor, and all this has held for
    :data:`HANDOVER_HOLD_STEPS` control steps, as :func:`handover_check`."""
    in_zone = bool(zone.contains(data.xpos[object_body]))
    partners = contact_partners(data, object_geoms)
    on_both = all(bool(np.isin(partners, hand).any()) for hand in surgeon_hands)
    released, others = _released_and_others(partners, robot_hand_geoms, surgeon_geoms)
    rotation = data.xmat[object_body].reshape(3, 3)
    gaps = box_distance(data.site_xpos[robot_palm_sites], data.xpos[object_body], rotation, object_half)
    retracted = bool(np.all(gaps >= RETRACT_CLEARANCE))
    delivered = in_zone and on_both and released and retracted and others == 0 and not violated
    held = held_before + 1 if delivered else 0
    return TwoHandHandoverCheck(
        in_zone, on_both, released, retracted, others, violated, held, held >= HANDOVER_HOLD_STEPS
    )


@dataclass(frozen=True)
class Delivery:
    """An object that reached the surgeon: ``mode`` ``"handover"`` (into the hand, per
    :func:`handover_check`) or ``"place"`` (at rest on the handover table, released), at ``time`` s."""

    object: str
    mode: str
    time: float


@dataclass(frozen=True)
class WorkflowCheck:
    delivered: tuple[str, ...]  # required objects delivered in their required mode, in delivery order
    in_order: bool  # every required delivery so far came in the required order
    unplanned: tuple[str, ...]  # deliveries the procedure did not ask for (or in the wrong mode)
    complete: bool  # every required delivery happened
    success: bool


def workflow_check(needs: Sequence[tuple[str, str]], deliveries: Sequence[Delivery]) -> WorkflowCheck:
    """The paper's trial success: every assistance need of the procedure delivered (object, mode), in
    the required order, and no unplanned assistance. ``needs`` is the required order; the task
    budget is the episode's time limit, enforced by the environment's truncation, not here."""
    required = list(needs)
    planned = [d for d in deliveries if (d.object, d.mode) in required]
    unplanned = tuple(d.object for d in deliveries if (d.object, d.mode) not in required)
    order = [(d.object, d.mode) for d in planned]
    in_order = order == required[: len(order)]
    complete = len(order) == len(required)
    success = complete and in_order and not unplanned
    return WorkflowCheck(tuple(d.object for d in planned), in_order, unplanned, complete, success)
