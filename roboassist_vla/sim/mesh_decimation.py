"""Quadric decimation of visual meshes, done once at install time.

Rendering on llvmpipe (CPU OpenGL) is geometry-bound: the stock G1 STLs cost 100-900 ms per
640x480 frame. Visual meshes only need to look right at camera distance, so each is reduced to
at most ``max_faces`` triangles with ``fast-simplification`` (quadric error metric).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np


def decimate_mesh(vertices: np.ndarray, faces: np.ndarray, max_faces: int) -> tuple[np.ndarray, np.ndarray]:
    """Reduce a triangle mesh to at most ``max_faces`` faces (returned unchanged if already smaller)."""
    import fast_simplification

    if len(faces) <= max_faces:
        return vertices, faces
    reduction = 1.0 - max_faces / len(faces)
    out_vertices, out_faces = fast_simplification.simplify(
        vertices.astype(np.float32), faces.astype(np.int32), target_reduction=reduction
    )
    return out_vertices, out_faces


def decimate_stl_folder(src: Path, dst: Path, names: list[str], max_faces: int) -> dict[str, int]:
    """Write a decimated binary STL to ``dst/name`` for each ``src/name``.

    Returns the total triangle count before and after, as ``{"original": n0, "decimated": n1}``.
    """
    import trimesh

    dst.mkdir(parents=True, exist_ok=True)
    before = after = 0
    for name in names:
        mesh = trimesh.load(src / name, force="mesh")
        vertices, faces = decimate_mesh(np.asarray(mesh.vertices), np.asarray(mesh.faces), max_faces)
        before += len(mesh.faces)
        after += len(faces)
        trimesh.Trimesh(vertices=vertices, faces=faces, process=False).export(dst / name, file_type="stl")
    return {"original": before, "decimated": after}
