"""The sampler's rejection of invalid scenes: deterministic, bounded, and invisible to valid seeds."""

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from roboassist_vla.sim.exceptions import ConfigError, InvalidSceneError, PlacementError
from roboassist_vla.sim.scene import OBJECT_CLASSES, RandomizationConfig, SpawnRegion
from roboassist_vla.sim.scene.randomization import check_episode, sample_episode
from roboassist_vla.sim.scene.tables import STERILE_TABLE, TableLayout

TABLES = TableLayout().tables()
STERILE = TABLES[STERILE_TABLE]
# A cup target 11 cm inside the sterile table's near (-y) edge, +-4 cm, as the grasp task places it.
REGIONS = {"blue_capped_cup": SpawnRegion(STERILE_TABLE, tuple(STERILE.to_world((0.1, -0.19))), (0.04, 0.04))}
NEW = RandomizationConfig()
OLD = replace(NEW, reject_invalid=False)


def _sample(seed, cfg=NEW, classes=OBJECT_CLASSES, regions=REGIONS):
    rng = np.random.default_rng(seed)
    return sample_episode(rng, cfg, TABLES, dict(classes), regions, seed=seed), rng


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_same_seed_same_scene(seed):
    (a, _), (b, _) = _sample(seed), _sample(seed)
    assert a == b
    assert check_episode(a, OBJECT_CLASSES, TABLES, REGIONS).valid


def test_valid_seeds_keep_their_scene_and_invalid_ones_get_a_valid_one():
    valid_first = changed = 0
    for seed in range(200):
        old, old_rng = _sample(seed, OLD)
        new, new_rng = _sample(seed)
        # The generator advances as before for every seed: later draws (the surgeon's script) keep.
        assert new_rng.bit_generator.state == old_rng.bit_generator.state
        assert check_episode(new, OBJECT_CLASSES, TABLES, REGIONS).valid
        if check_episode(old, OBJECT_CLASSES, TABLES, REGIONS).valid:
            valid_first += 1
            assert new == old and new.placement_draws == 1, seed
        else:
            changed += 1
            assert new.objects != old.objects and new.placement_draws > 1
            assert new == replace(old, objects=new.objects, placement_draws=new.placement_draws)
    assert valid_first > 150 and changed > 0  # both branches exercised


def test_a_scene_that_cannot_be_made_valid_names_the_object_in_one_line():
    cfg = replace(NEW, min_target_gap=0.6, max_scene_tries=5)  # no room for the target's gap on this table
    with pytest.raises(InvalidSceneError) as err:
        _sample(3, cfg)
    message = str(err.value)
    assert "\n" not in message and err.value.obj == "blue_capped_cup"
    assert message.startswith("no valid scene in 5 tries: blue_capped_cup is ") and "600 mm" in message


def test_a_set_that_never_fits_still_fails_with_the_placement_error_without_rejection():
    crowded = {f"box_{k}": OBJECT_CLASSES["aluminum_box"] for k in range(8)}
    with pytest.raises(PlacementError, match="a set that fits on sterile_table"):
        _sample(0, OLD, crowded, {})
    with pytest.raises(InvalidSceneError, match="no free spot for"):
        _sample(0, replace(NEW, max_scene_tries=2), crowded, {})


def test_bad_rejection_settings_name_the_field():
    with pytest.raises(ConfigError, match=r"randomization\.max_scene_tries"):
        RandomizationConfig(max_scene_tries=0)
    with pytest.raises(ConfigError, match=r"randomization\.min_target_gap"):
        RandomizationConfig(min_target_gap=-0.01)


def test_nominal_scenes_are_checked_too():
    nominal = replace(NEW, enabled=False)
    for seed in range(20):
        sample, _ = _sample(seed, nominal)
        assert check_episode(sample, OBJECT_CLASSES, TABLES, REGIONS).valid
