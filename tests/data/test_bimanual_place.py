"""The two-hand place of the aluminium box and the surgical drape: PlaceEnv's two-hand held start (both
hands, established by physics and verified), its 26-number layout, and BimanualPlaceExpert putting each
class down in the target area in real physics (state-only envs)."""

from dataclasses import replace

import numpy as np
import pytest

from roboassist_vla.data.collection import RecordConfig, expert_class, repo_id, skill_layout, validate
from roboassist_vla.data.experts import run_expert_episode
from roboassist_vla.data.experts.bimanual_place import BimanualPlaceExpert, place_expert
from roboassist_vla.envs.in_hand import InHandStartError
from roboassist_vla.envs.registration import EPISODE_STEPS
from roboassist_vla.envs.tasks import HandoverEnv, PlaceEnv
from roboassist_vla.envs.two_hand_start import TwoHandHeldStart
from roboassist_vla.sim.exceptions import ConfigError
from roboassist_vla.sim.scene.contacts import touching

BOX = "aluminum_box"
DRAPE = "surgical_drape"
# Seeds of the 50-seed benchmark (bench/place_handover.py, 50/50 per class) that succeed earliest, so
# the episodes stay short: box seed 9 (step 44), drape seed 49 (step 45).
SEEDS = {BOX: 9, DRAPE: 49}


@pytest.fixture(scope="module")
def envs():
    built = {name: PlaceEnv(name, obs_type="state") for name in (BOX, DRAPE)}
    yield built
    for env in built.values():
        env.close()


def test_a_two_hand_place_drives_both_arms_26_numbers(envs):
    for name, env in envs.items():
        assert env.layout.arms == "both" and env.action_space.shape == (26,), name
        layout = skill_layout(RecordConfig(skill="place", object=name))
        assert layout.arms == "both" and len(layout.action_names()) == 26
        assert isinstance(expert_class("place")(env), BimanualPlaceExpert)
    assert skill_layout(RecordConfig(skill="place", object="gauze")).arms == "right"
    # 26-dim places get a dataset of their own; the one-hand ones share roboassist/place.
    assert repo_id("place", BOX) == repo_id("place", DRAPE) == "roboassist/place_two_hand"
    assert repo_id("place", "gauze") == repo_id("place", None) == "roboassist/place"
    validate(RecordConfig(skill="place", source="teleop", object=BOX))  # teleop drives both palms
    with pytest.raises(ConfigError, match=r"env\.arms"):
        PlaceEnv(BOX, arms="right", obs_type="state")
    with pytest.raises(ConfigError, match=r"env\.arms"):  # the two-hand handover drives both arms
        HandoverEnv(BOX, arms="right", obs_type="state")


@pytest.mark.parametrize("name", [BOX, DRAPE])
def test_the_start_holds_the_object_in_both_hands_only(envs, name):
    env = envs[name]
    env.reset(seed=SEEDS[name])
    start = env.held_start
    assert isinstance(start, TwoHandHeldStart) and start.slip < 0.01
    _, geoms = env.object_ids(name)
    for side in ("left", "right"):  # each hand touches it: carried in two hands, not balanced on one
        assert touching(env.data, geoms, env.hand_geoms(side)), side
    top = env.scene.tables["handover_table"].top_geom
    assert not touching(env.data, geoms, np.array([env.model.geom(top).id]))


def test_the_start_refuses_a_grip_that_does_not_hold(envs):
    env = envs[DRAPE]
    start = env._in_hand
    good = start.two_hand_style
    # Palms stopping 3 cm outside the drape's end faces instead of squeezing them: it falls.
    start.two_hand_style = replace(good, squeeze=-0.03)
    try:
        with pytest.raises(InHandStartError, match="does not touch the hand"):
            env.reset(seed=SEEDS[DRAPE])
    finally:
        start.two_hand_style = good


@pytest.mark.parametrize("name", [BOX, DRAPE])
def test_the_expert_places_the_object_in_the_target_area_and_lets_go(envs, name):
    env = envs[name]
    expert = place_expert(env)
    result = run_expert_episode(env, expert, SEEDS[name], EPISODE_STEPS["place"], finish=True)
    # PlaceEnv's predicate (in the area, on the table top, at rest, neither hand touching), when it
    # first held and again after the retract.
    assert result.success and result.success_at_end, result.check
    assert result.check["in_area"] and result.check["released"]
