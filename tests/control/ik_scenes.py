"""The operating room of the per-skill tasks for the IK tests: the G1 at a table's station, ready pose.

Real scene, no physics needed for IK claims: the mocap pelvis is put at the station the tasks use
(``table_station``, the scene's ``station_distance`` from the table's edge) and the arms in the
environments' ``READY_POSE``, kinematically.
"""

from __future__ import annotations

import functools
import itertools

import mujoco
import numpy as np

import roboassist_vla.sim  # noqa: F401  (chooses MUJOCO_GL before mujoco renders)
from roboassist_vla.envs.base import READY_POSE
from roboassist_vla.sim.poses import apply_pose
from roboassist_vla.sim.robot import PELVIS_HEIGHT, G1Config
from roboassist_vla.sim.scene.operating_room import (
    OperatingRoomConfig,
    SceneInfo,
    build_operating_room,
    set_base_pose,
    table_station,
)


@functools.cache
def operating_room() -> tuple[mujoco.MjModel, SceneInfo]:
    """The nominal operating room (mocap pelvis, no onboard cameras), built once per test session."""
    robot = G1Config(floating_base=False, onboard_cameras=False)
    return build_operating_room(OperatingRoomConfig(robot=robot))


def at_table(table: str) -> tuple[mujoco.MjModel, SceneInfo, mujoco.MjData]:
    """(model, scene, data) with the robot at ``table``'s station in the ready pose."""
    model, scene = operating_room()
    data = mujoco.MjData(model)
    set_base_pose(model, data, table_station(scene.tables[table].config, scene.config.station_distance))
    apply_pose(model, data, READY_POSE)
    return model, scene, data


def top_height(scene: SceneInfo, table: str) -> float:
    """Height of ``table``'s top above the standing pelvis (the robot frame's z), m."""
    return scene.tables[table].top_z - PELVIS_HEIGHT


def table_tops(scene: SceneInfo) -> tuple[str, ...]:
    """The top geoms of every table: what the IK's table avoidance is given."""
    return tuple(table.top_geom for table in scene.tables.values())


def forearm_and_hand_clearance(model: mujoco.MjModel, data: mujoco.MjData, top: str, sides) -> float:
    """Smallest signed distance (m, negative inside) from any colliding geom of ``sides``' forearm and
    hand to the box ``top`` at ``data``'s state, measured independently of the IK's own bookkeeping:
    capsules by ``mj_geomDistance``, the palm box (whose box-box distance MuJoCo 3.11 sometimes gets
    wrong) by a dense grid of points on its surface against the top box."""
    prefixes = tuple(f"{side}_{part}" for side in sides for part in ("elbow", "wrist", "hand"))
    geoms = [
        g
        for g in range(model.ngeom)
        if (model.geom_contype[g] or model.geom_conaffinity[g])
        and model.body(model.geom_bodyid[g]).name.startswith(prefixes)
    ]
    assert len(geoms) == 13 * len(sides)  # elbow capsule, palm box, 11 finger capsules per side
    b = model.geom(top).id
    distances = []
    for g in geoms:
        if model.geom_type[g] != mujoco.mjtGeom.mjGEOM_BOX:
            distances.append(mujoco.mj_geomDistance(model, data, g, b, 1.0, None))
            continue
        grid = np.linspace(-1.0, 1.0, 9)
        faces = [
            np.insert(np.array(uv), axis, sign, axis=1)
            for axis in range(3)
            for sign in (-1.0, 1.0)
            for uv in [list(itertools.product(grid, grid))]
        ]
        local = np.vstack(faces) * model.geom_size[g]
        points = data.geom_xpos[g] + local @ data.geom_xmat[g].reshape(3, 3).T
        in_top = (points - data.geom_xpos[b]) @ data.geom_xmat[b].reshape(3, 3)
        excess = np.abs(in_top) - model.geom_size[b]
        signed = np.linalg.norm(np.maximum(excess, 0.0), axis=1) + np.minimum(excess.max(axis=1), 0.0)
        distances.append(float(signed.min()))
    return min(distances)
