"""Planar paths around convex footprints, and walking one around a table in physics."""

import itertools
import math

import mujoco
import numpy as np
import pytest

from roboassist_vla.control import ControlConfigError, Pose2D, WholeBodyController, go_to
from roboassist_vla.control.path_planner import Footprint, PathPlannerConfig, plan_path
from roboassist_vla.sim.robot import G1Config, compile_spec, load_g1_spec

TABLE = Footprint.rectangle(1.2, 0.0, 0.3, 0.5)  # 0.6 x 1.0 m, across the straight line to the goal


def clearance_along(points):
    """Distance of each point to the (axis-aligned) table footprint."""
    p = np.asarray(points)[:, :2]
    dx = np.maximum(np.abs(p[:, 0] - 1.2) - 0.3, 0.0)
    dy = np.maximum(np.abs(p[:, 1]) - 0.5, 0.0)
    return np.hypot(dx, dy)


def test_clear_line_needs_no_waypoints():
    assert plan_path((0.0, 0.0), (2.0, 2.0), [Footprint.disc(1.0, -1.0, 0.3)]) == []


def test_path_goes_around_the_table_with_clearance():
    cfg = PathPlannerConfig(clearance=0.35)
    waypoints = plan_path((0.0, 0.0), (2.4, 0.0), [TABLE], cfg)
    assert waypoints
    legs = [(0.0, 0.0), *waypoints, (2.4, 0.0)]
    dense = np.concatenate([np.linspace(a, b, 50) for a, b in itertools.pairwise(legs)])
    assert clearance_along(dense).min() >= cfg.clearance - 1e-6
    length = sum(math.dist(a, b) for a, b in itertools.pairwise(legs))
    assert length < 2.4 + 2 * 0.9  # shorter than going around the far corners the long way


def test_start_inside_an_obstacle_and_no_way_through_are_errors():
    with pytest.raises(ControlConfigError, match=r"plan_path\.start"):
        plan_path((1.2, 0.0), (3.0, 0.0), [TABLE])
    # The goal walled in on all four sides (the grown walls overlap at the corners).
    box = [
        Footprint.rectangle(2.0, 1.0, 1.1, 0.1),
        Footprint.rectangle(2.0, -1.0, 1.1, 0.1),
        Footprint.rectangle(1.0, 0.0, 0.1, 1.1),
        Footprint.rectangle(3.0, 0.0, 0.1, 1.1),
    ]
    with pytest.raises(ControlConfigError, match=r"plan_path\.goal"):
        plan_path((0.0, 0.0), (2.0, 0.0), box, PathPlannerConfig(clearance=0.3))


def test_walks_around_a_table_to_the_far_side(policy_files):
    spec, names = load_g1_spec(G1Config(onboard_cameras=False))
    spec.option.timestep = 0.002
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.worldbody.add_geom(
        name="table", type=mujoco.mjtGeom.mjGEOM_BOX, pos=[1.2, 0.0, 0.36], size=[0.3, 0.5, 0.36]
    )
    model = compile_spec(spec)
    data = mujoco.MjData(model)
    controller = WholeBodyController(model, names)
    controller.reset(data, seed=0)
    waypoints = plan_path((0.0, 0.0), (2.4, 0.0), [TABLE])
    result = go_to(controller, data, Pose2D(2.4, 0.0, 0.0), waypoints=waypoints, timeout=25.0, strict=True)
    assert result.position_error <= 0.05
    assert (
        clearance_along(result.path).min() > 0.25
    )  # the pelvis keeps ~the clearance (corners are cut a little)
