"""Sizes of a compiled model, for `roboassist info`, the demo and the benchmarks."""

from __future__ import annotations

from dataclasses import asdict, dataclass

import mujoco
import numpy as np


def visual_triangle_count(model: mujoco.MjModel) -> int:
    """Triangles of the mesh geoms that default rendering draws (geom groups 0-2)."""
    visible = (model.geom_type == mujoco.mjtGeom.mjGEOM_MESH) & (model.geom_group <= 2)
    mesh_ids = model.geom_dataid[visible]
    return int(model.mesh_facenum[mesh_ids].sum()) if len(mesh_ids) else 0


@dataclass(frozen=True)
class ModelSummary:
    nq: int
    nv: int
    nu: int
    nbody: int
    ngeom: int
    ncam: int
    triangles: int
    mass_kg: float

    @classmethod
    def of(cls, model: mujoco.MjModel) -> ModelSummary:
        return cls(
            nq=model.nq, nv=model.nv, nu=model.nu, nbody=model.nbody, ngeom=model.ngeom, ncam=model.ncam,
            triangles=visual_triangle_count(model), mass_kg=float(np.sum(model.body_mass)),
        )  # fmt: skip

    def line(self) -> str:
        return " ".join(
            f"{k}={v:.1f}" if isinstance(v, float) else f"{k}={v}" for k, v in asdict(self).items()
        )
