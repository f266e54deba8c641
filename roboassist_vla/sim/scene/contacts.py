"""Contact queries between groups of geoms (ids), vectorised over MuJoCo's active contact list.

Used for the success predicates ("held by the hand only", "in the surgeon's hand") and for the
surgeon's contact-force readout. Forces are in newtons, in the contact frame (index 0 = normal).
"""

from __future__ import annotations

import mujoco
import numpy as np


def _pair_mask(data: mujoco.MjData, group_a: np.ndarray, group_b: np.ndarray) -> np.ndarray:
    pairs = data.contact.geom[: data.ncon]
    in_a0, in_a1 = np.isin(pairs[:, 0], group_a), np.isin(pairs[:, 1], group_a)
    in_b0, in_b1 = np.isin(pairs[:, 0], group_b), np.isin(pairs[:, 1], group_b)
    return (in_a0 & in_b1) | (in_a1 & in_b0)


def touching(data: mujoco.MjData, group_a: np.ndarray, group_b: np.ndarray) -> bool:
    """Whether any active contact joins a geom of ``group_a`` to one of ``group_b``."""
    return data.ncon > 0 and bool(_pair_mask(data, group_a, group_b).any())


def contact_partners(data: mujoco.MjData, group: np.ndarray) -> np.ndarray:
    """Ids of every geom outside ``group`` that is in contact with a geom of ``group``."""
    if data.ncon == 0:
        return np.zeros(0, dtype=int)
    pairs = data.contact.geom[: data.ncon]
    in0, in1 = np.isin(pairs[:, 0], group), np.isin(pairs[:, 1], group)
    partners = np.concatenate([pairs[in0 & ~in1, 1], pairs[in1 & ~in0, 0]])
    return np.unique(partners)


def contact_normal_force(
    model: mujoco.MjModel, data: mujoco.MjData, group_a: np.ndarray, group_b: np.ndarray
) -> float:
    """Sum of the normal forces of the active contacts between the two groups, N."""
    if data.ncon == 0:
        return 0.0
    wrench = np.zeros(6)
    total = 0.0
    for i in np.flatnonzero(_pair_mask(data, group_a, group_b)):
        mujoco.mj_contactForce(model, data, int(i), wrench)
        total += abs(wrench[0])
    return total
