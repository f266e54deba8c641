"""The navigation skill in the operating room: approach poses and a real walk between tables."""

import math

import pytest

from roboassist_vla.envs.workflow import WorkflowEnv
from roboassist_vla.runtime.table_navigation import (
    OMEGA_CLEARANCE_M,
    STAGING_M,
    approach_pose,
    room_footprints,
    walk_to_table,
)
from roboassist_vla.sim.exceptions import ConfigError
from roboassist_vla.sim.scene.tables import HANDOVER_TABLE, OPERATING_TABLE, STERILE_TABLE, TableLayout


@pytest.fixture(scope="module")
def env():
    env = WorkflowEnv(obs_type="state")
    env.reset(seed=4)
    yield env
    env.close()


def test_approach_poses_face_their_table_and_stay_out_of_omega(env):
    tables = env.sample.tables
    for name in (STERILE_TABLE, HANDOVER_TABLE, OPERATING_TABLE):
        pose = approach_pose(tables, name, env.omega)
        table = tables[name]
        to_table = math.atan2(table.center[1] - pose.y, table.center[0] - pose.x)
        assert abs(math.remainder(to_table - pose.yaw, math.tau)) < math.radians(60)  # faces the table
        if name == OPERATING_TABLE:
            assert env.omega.clearance((pose.x, pose.y)) >= OMEGA_CLEARANCE_M
    with pytest.raises(ConfigError, match=r"navigation\.table='scrub_sink'"):
        approach_pose(tables, "scrub_sink", env.omega)


def test_the_path_goes_around_tables_and_the_surgeon(env):
    footprints = room_footprints(env.sample.tables, env.omega)
    assert len(footprints) == len(TableLayout().tables()) + 1  # three tops + the surgeon's disc
    assert STAGING_M > 0.3


@pytest.mark.parametrize(("table", "seed"), [(HANDOVER_TABLE, 4), (OPERATING_TABLE, 5)])
def test_walks_from_the_sterile_table_to_a_table_within_the_targets(env, table, seed):
    env.reset(seed=seed)
    goal, result = walk_to_table(env.controller, env.data, env.sample.tables, table, env.omega)
    assert result.arrived, (result.position_error, result.heading_error, result.duration)
    assert result.position_error <= 0.05 and abs(result.heading_error) <= math.radians(5)
    assert min(env.omega.clearance(p[:2]) for p in result.path) > 0.0
    assert env.controller.policy.base_height_and_tilt(env.data)[0] > 0.7
    x, y, _ = env.base_pose()
    assert math.dist((x, y), (goal.x, goal.y)) <= 0.05
