"""The tasks' scene sampling with rejection: seeds whose scene was valid keep it bit for bit, the
others (grasp_blue_capped_cup seed 17: a bottle 11 mm beside the cup) get a valid one. Sampling only:
no physics step."""

from dataclasses import replace

import pytest

from roboassist_vla.envs.tasks import GraspEnv
from roboassist_vla.envs.workflow import WorkflowEnv
from roboassist_vla.runtime.work_stations import instrument_row
from roboassist_vla.sim.scene import OBJECT_CLASS_NAMES, OperatingRoomConfig

OLD_SCENE = OperatingRoomConfig(
    randomization=replace(OperatingRoomConfig().randomization, reject_invalid=False)
)


def _envs(make):
    old, new = make(OLD_SCENE), make(None)
    yield old, new
    old.close()
    new.close()


@pytest.fixture(scope="module", params=OBJECT_CLASS_NAMES)
def grasp_envs(request):
    yield from _envs(lambda scene: GraspEnv(request.param, obs_type="state", scene=scene))


@pytest.fixture(scope="module")
def row_envs():
    objects = ("surgical_instrument", "gauze")
    spawn = instrument_row(OperatingRoomConfig().tables.sterile_table, objects)
    yield from _envs(lambda scene: WorkflowEnv(base="kinematic", obs_type="state", on_table=objects,
                                               spawn=spawn, scene=scene))  # fmt: skip


def _assert_valid_seeds_keep_their_scene(old_env, new_env, seeds=range(200)):
    kept = 0
    for seed in seeds:
        old, new = old_env.sample_scene(seed), new_env.sample_scene(seed)
        assert new_env.check_scene(new).valid, seed
        if old_env.check_scene(old).valid:
            assert new == old, seed  # bit-identical: every float of the episode
            kept += 1
        else:  # only the objects move
            assert new == replace(old, objects=new.objects, placement_draws=new.placement_draws), seed
    assert kept >= 0.8 * len(seeds)


def test_grasp_scenes_valid_before_are_unchanged(grasp_envs):
    _assert_valid_seeds_keep_their_scene(*grasp_envs)


def test_instrument_row_scenes_valid_before_are_unchanged(row_envs):
    _assert_valid_seeds_keep_their_scene(*row_envs)


def test_cup_seed_17_had_a_touching_bottle_and_now_has_room():
    old_env, env = (
        GraspEnv("blue_capped_cup", obs_type="state", scene=OLD_SCENE),
        GraspEnv("blue_capped_cup", obs_type="state"),
    )
    before = old_env.check_scene(old_env.sample_scene(17)).problems
    assert [(p.kind, p.obj, p.other) for p in before] == [("too_close", "blue_capped_cup", "bottle")]
    assert before[0].value < 0.016  # closer than one finger's thickness
    env.reset(seed=17)  # the scene reset builds is the one sample_scene draws
    assert env.sample == env.sample_scene(17) and env.check_scene(env.sample).valid
    old_env.close()
    env.close()
