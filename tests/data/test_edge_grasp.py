"""The edge grasp expert drags a flat box over the table edge and pinches the overhang, in real physics."""

import math

import numpy as np
import pytest

from roboassist_vla.control.exceptions import ControlConfigError
from roboassist_vla.data.experts import run_episode
from roboassist_vla.data.experts.edge_grasp import EdgeGraspExpert, box_span_on_line, table_edge
from roboassist_vla.data.experts.grasp_experts import grasp_expert
from roboassist_vla.envs.tasks import GraspEnv
from roboassist_vla.sim.robot import PELVIS_HEIGHT
from roboassist_vla.sim.scene.tables import STERILE_TABLE

# Seeds 0 and 4 succeed in the 50-seed benchmark (bench/experts.py) and start far from the edge:
# the object's centre line is 8.5 and 9.1 cm short of it, so the rake has to drag it ~13 cm.
GOOD_SEEDS = (0, 4)


@pytest.fixture(scope="module")
def env():
    env = GraspEnv("gauze", obs_type="state")
    yield env
    env.close()


def test_box_span_on_line_of_turned_and_missed_boxes():
    half = np.array([0.05, 0.03])
    assert box_span_on_line(np.array([0.1, 0.2]), 0.0, half, 0.2) == pytest.approx((0.05, 0.15))
    assert box_span_on_line(np.array([0.1, 0.2]), math.pi / 2, half, 0.2) == pytest.approx((0.07, 0.13))
    # A square turned 45 deg: the centre line runs corner to corner.
    square = np.array([0.05, 0.05])
    assert box_span_on_line(np.zeros(2), math.pi / 4, square, 0.0) == pytest.approx(
        (-0.05 * math.sqrt(2), 0.05 * math.sqrt(2))
    )
    assert all(math.isnan(v) for v in box_span_on_line(np.zeros(2), 0.0, half, 0.05))


def test_table_edge_is_the_near_side_of_the_jittered_sterile_table(env):
    env.reset(seed=0)
    edge = table_edge(env.model, env.data, env.scene.tables[STERILE_TABLE].top_geom)
    table = env.scene.tables[STERILE_TABLE].config
    jitter = env.scene.config.randomization
    # The station stands station_distance in front of the nominal edge; the table is shifted and turned
    # by at most table_xy_jitter / table_yaw_jitter.
    distance = env.scene.config.station_distance
    assert edge.origin[0] == pytest.approx(distance, abs=jitter.table_xy_jitter + 0.005)
    assert abs(edge.origin[1]) < 0.01  # the point of the edge nearest the pelvis
    assert edge.origin[2] == pytest.approx(table.height - PELVIS_HEIGHT, abs=1e-6)
    assert math.acos(float(edge.inward[0])) <= jitter.table_yaw_jitter + 1e-6
    assert edge.from_robot(edge.to_robot(np.array([0.1, -0.2, 0.03]))) == pytest.approx([0.1, -0.2, 0.03])


def test_registry_picks_the_edge_grasp_for_flat_classes(env):
    assert isinstance(grasp_expert(env), EdgeGraspExpert)


def test_a_class_that_is_not_one_box_is_refused():
    bottle = GraspEnv("bottle", obs_type="state")
    try:
        with pytest.raises(ControlConfigError, match=r"env\.target"):
            EdgeGraspExpert(bottle)
    finally:
        bottle.close()


@pytest.mark.parametrize("seed", GOOD_SEEDS)
def test_gauze_is_dragged_over_the_edge_pinched_and_lifted(env, seed):
    expert = EdgeGraspExpert(env)
    _, info = env.reset(seed=seed)
    expert.reset(seed)
    start = expert.overhang(info)
    assert start < -0.05  # well inside the table: no pinch without the drag
    result = run_episode(env, expert, seed)
    assert result.success, result
    assert result.phase == "lift"
    check = env.unwrapped._check()
    assert check.lift >= 0.05 and check.other_contacts == 0


def test_same_seed_gives_the_same_episode_and_seeds_differ(env):
    expert = EdgeGraspExpert(env)

    def actions(seed: int) -> np.ndarray:
        obs, info = env.reset(seed=seed)
        expert.reset(seed)
        out = []
        for _ in range(50):  # through reach and lower into the rake
            action = expert.act(obs, info)
            obs, *_, info = env.step(action)
            out.append(action)
        return np.array(out)

    first = actions(3)
    np.testing.assert_array_equal(first, actions(3))
    assert not np.allclose(first, actions(5))
