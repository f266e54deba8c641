"""Dataset recipes: the committed ones parse; a bad field is a one-line error naming it."""

from pathlib import Path

import pytest

from roboassist_vla.data.recipes import RecipeError, load_recipe
from roboassist_vla.envs.in_hand import IN_HAND_CLASSES
from roboassist_vla.sim.scene.objects import OBJECT_CLASS_NAMES

DATASETS = Path(__file__).resolve().parents[2] / "datasets"


def test_small_recipe_has_two_short_episodes_per_skill():
    recipe = load_recipe(DATASETS / "small.yaml")
    assert [c.skill for c in recipe.datasets] == ["grasp", "place", "handover"]
    for cfg in recipe.datasets:
        assert cfg.episodes == 2 and cfg.keep_failures and cfg.max_steps is not None
        assert (cfg.width, cfg.height) == (32, 32) and cfg.cameras == ["global", "head", "wrist"]


def test_full_recipe_covers_every_grasp_class_place_and_handover():
    recipe = load_recipe(DATASETS / "full.yaml")
    grasp = [c.object for c in recipe.datasets if c.skill == "grasp"]
    assert grasp == list(OBJECT_CLASS_NAMES)
    assert {c.skill for c in recipe.datasets} == {"grasp", "place", "handover"}
    assert not any(c.keep_failures for c in recipe.datasets)
    # Place and handover with every class a hand can hold; entries sharing a dataset never share a seed.
    for skill in ("place", "handover"):
        entries = [c for c in recipe.datasets if c.skill == skill]
        two_hand = {"surgical_drape", "aluminum_box"} if skill == "place" else set()
        assert {c.object for c in entries} == set(IN_HAND_CLASSES) | two_hand
        seeds = [s for c in entries for s in range(c.seed, c.seed + c.episodes)]
        assert len(seeds) == len(set(seeds))


@pytest.mark.parametrize(
    "text,named",
    [
        ("datasets:\n  - {skill: grasp, objekt: bottle}\n", "datasets[0].objekt: unknown field"),
        (
            "datasets:\n  - {skill: grasp, object: bottle, episodes: two}\n",
            "datasets[0].episodes: 'two' is not int",
        ),
        ("datasets:\n  - {skill: grasp, object: bottle, keep_failures: 1}\n", "datasets[0].keep_failures"),
        ("datasets:\n  - {skill: fly}\n", "datasets[0].skill: 'fly'"),
        ("datasets:\n  - {skill: grasp, object: scalpel}\n", "datasets[0].object: 'scalpel'"),
        ("datasets:\n  - {skill: grasp, objects: [bottle, scalpel]}\n", "datasets[0].object: 'scalpel'"),
        ("defaults: {width: 16}\ndatasets:\n  - {skill: place}\n", "datasets[0].width: 16"),
        ("defaults: {fps: 30.5}\ndatasets:\n  - {skill: place}\n", "defaults.fps: 30.5 is not int"),
        ("dataset:\n  - {skill: place}\n", "dataset: unknown field"),
        ("datasets: []\n", "datasets: expected a non-empty list"),
        ("datasets:\n  - {skill: place}\n  - {skill: place}\n", "datasets[1]: records ('place', None) again"),
        ("datasets:\n  - {skill: grasp, object: cup, objects: all}\n", "datasets[0].objects: give either"),
        ("datasets: [\n", "yaml:"),
    ],
)
def test_bad_recipe_field_is_a_one_line_error_naming_it(tmp_path, text, named):
    path = tmp_path / "recipe.yaml"
    path.write_text(text)
    with pytest.raises(RecipeError) as err:
        load_recipe(path)
    message = str(err.value)
    assert named in message and "\n" not in message and str(path) in message


def test_objects_all_expands_to_one_dataset_per_class(tmp_path):
    path = tmp_path / "recipe.yaml"
    path.write_text("defaults: {episodes: 3}\ndatasets:\n  - {skill: grasp, objects: all, seed: 7}\n")
    configs = load_recipe(path).datasets
    assert [c.object for c in configs] == list(OBJECT_CLASS_NAMES)
    assert all(c.episodes == 3 and c.seed == 7 for c in configs)
