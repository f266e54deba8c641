"""Real-physics fixtures of the control tests: the default G1 (Inspire hands) on a floor, free base.

The locomotion policy is fetched at install time (``roboassist assets``); when it is absent the
fixtures fail with the one-line error that names the missing file.
"""

import mujoco
import pytest

import roboassist_vla.sim  # noqa: F401  (chooses MUJOCO_GL before mujoco is imported)
from roboassist_vla.control import PolicyAssetError, WholeBodyConfig, WholeBodyController
from roboassist_vla.control.locomotion_assets import locate_policy
from roboassist_vla.sim.physics import set_physics_options
from roboassist_vla.sim.robot import G1Config, compile_spec, load_g1_spec
from roboassist_vla.sim.stage import StageConfig, build_stage


@pytest.fixture(scope="session")
def policy_files():
    try:
        return locate_policy("fastsac")
    except PolicyAssetError as err:
        message = str(err)
    pytest.fail(message, pytrace=False)  # outside the except: no chained traceback, one line


@pytest.fixture(scope="session")
def walking_stage():
    """(model, names) of the G1 with Inspire hands on a floor, free base, no onboard cameras."""
    return build_stage(StageConfig(robot=G1Config(onboard_cameras=False)))


@pytest.fixture(scope="session")
def controller(walking_stage, policy_files):
    model, names = walking_stage
    return WholeBodyController(model, names, WholeBodyConfig())


@pytest.fixture
def data(walking_stage):
    model, _ = walking_stage
    return mujoco.MjData(model)


TABLE_TOP = 0.72  # m, world
TABLE_FRONT = 0.27  # m in front of the pelvis


def _table_spec():
    """The G1 spec with a table top in front of it (x from 0.30 m, top at 0.72 m).

    The hand geoms are given collision bits here (2) that meet the table's (3) but not the robot's
    own (1): as built by ``sim/hands/inspire.py`` they inherit the stock model's non-colliding
    default class (contype = conaffinity = 0) and would pass through everything.
    """
    spec, names = load_g1_spec(G1Config(onboard_cameras=False))
    set_physics_options(spec, timestep=0.002)
    spec.worldbody.add_geom(
        name="table", type=mujoco.mjtGeom.mjGEOM_BOX, pos=[TABLE_FRONT + 0.28, 0.0, TABLE_TOP - 0.02],
        size=[0.28, 0.4, 0.02], contype=3, conaffinity=3,
    )  # fmt: skip
    for hand in (names.left_hand, names.right_hand):
        for geom in hand.geoms:
            spec.geom(geom).contype = 2
            spec.geom(geom).conaffinity = 2
    return spec, names


BOTTLE = (0.34, -0.19)  # m, world: on the table, in front of the right hand


@pytest.fixture(scope="session")
def bottle_stage():
    """(model, names): the table scene of :func:`_table_spec` with a free 0.3 kg bottle (r 3 cm, h 20 cm)."""
    spec, names = _table_spec()
    bottle = spec.worldbody.add_body(name="bottle", pos=[*BOTTLE, TABLE_TOP + 0.1])
    bottle.add_freejoint()
    bottle.add_geom(
        name="bottle_geom", type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[0.03, 0.1, 0], mass=0.3,
        friction=[1.0, 0.02, 0.001], condim=4, contype=3, conaffinity=3,
    )  # fmt: skip
    return compile_spec(spec), names
