"""MimicGen-style augmentation: real scripted place and grasp demos recorded with `roboassist record`,
re-targeted to new seeds by `roboassist record --source=augmented`, the generated episodes replayed from
the saved dataset in a fresh sim; the grasp's world-relative lift segment."""

import re
from dataclasses import replace

import mink
import numpy as np
import pytest
from lerobot.datasets.lerobot_dataset import LeRobotDataset

from roboassist_vla.cli import main as cli_main
from roboassist_vla.data.augmentation import (
    AugmentConfig,
    DemoAugmenter,
    carried_poses,
    demos_of_variant,
    transit,
)
from roboassist_vla.data.collection import RecordConfig, dataset_root, record
from roboassist_vla.data.episode_log import read_episode_infos
from roboassist_vla.data.source_demos import (
    SegmentedDemo,
    SourceDatasetError,
    SourceEpisode,
    grasp_variant,
    lift_start,
    reference_frame,
)
from roboassist_vla.envs.tasks import GraspEnv, PlaceEnv

SOURCE_SEED, NEW_SEED, PER_SOURCE = 0, 100, 2
# The bottle starts in a real closed grasp and is set down by opening the hand, so where it lands
# follows the palm; an object tipped off the open palm (gauze) slides a seed-dependent distance
# (10 cm apart between source and re-targeted episode, measured after the thumb change).
PLACED = "bottle"
SMALL = {
    "skill": "place", "object": PLACED, "cameras": ["head"], "width": 32, "height": 32, "progress": False,
}  # fmt: skip


@pytest.fixture(scope="module")
def datasets(tmp_path_factory):
    """(source dataset folder, augmented dataset folder, augmented run's summary, its config)."""
    tmp = tmp_path_factory.mktemp("augment")
    source_cfg = RecordConfig(**SMALL, episodes=1, seed=SOURCE_SEED, root=tmp / "source")
    assert record(source_cfg).saved == 1  # the place expert's seed 0 succeeds (bench/place_handover.py)
    source = dataset_root(source_cfg)
    cfg = RecordConfig(**SMALL, source="augmented", seed=NEW_SEED, root=tmp / "augmented",
                       augment=AugmentConfig(source_root=source, per_source=PER_SOURCE))  # fmt: skip
    summary = record(cfg)
    return source, dataset_root(cfg), summary, cfg


def _episodes(root):
    """(sidecar record, actions) of every episode of the dataset at ``root``, read with stock LeRobot."""
    dataset = LeRobotDataset("roboassist/place", root=root)
    table = dataset.hf_dataset.with_format("numpy")
    episode, action = np.asarray(table["episode_index"]), np.stack(table["action"])
    infos = read_episode_infos(root, dataset.meta.total_episodes)
    return [(info, action[episode == info["episode_index"]]) for info in infos]


def _replay(env, seed, actions):
    """Success after each saved action from ``env.reset(seed)``, and where the object ended up in the
    target area's frame (x, y; m)."""
    env.reset(seed=seed)
    success = [env.step(a)[2] for a in actions]
    area = env.target_area()
    c, s = np.cos(area.yaw), np.sin(area.yaw)
    offset = env.data.body(env.scene.objects[PLACED].body).xpos[:2] - area.center
    return success, np.array([c * offset[0] + s * offset[1], -s * offset[0] + c * offset[1]])


def test_augmented_episodes_reach_success_when_replayed_from_the_dataset(datasets):
    source, root, summary, _ = datasets
    assert summary.attempted == PER_SOURCE
    assert summary.saved == summary.successes >= 1, summary.line()
    episodes = _episodes(root)
    assert len(episodes) == summary.saved
    env = PlaceEnv(PLACED, obs_type="state")
    try:
        ((source_info, source_actions),) = _episodes(source)
        _, source_spot = _replay(env, source_info["seed"], source_actions)
        for info, actions in episodes:
            assert info["source"] == "augmented" and info["success"]
            assert info["extra"]["source_episode"] == 0 and info["extra"]["source_seed"] == SOURCE_SEED
            assert NEW_SEED <= info["seed"] < NEW_SEED + PER_SOURCE
            success, spot = _replay(env, info["seed"], actions)
            assert success[-1] and not any(success[:-1])  # saved up to the step the predicate first held
            # re-targeted into the moved target area: the object lands where the source put it, relative
            # to the area (the table moves by up to ~3 cm between seeds)
            assert np.linalg.norm(spot - source_spot) < 0.015, (spot, source_spot)
    finally:
        env.close()


def test_generated_scenes_differ_from_the_source_and_generation_is_seeded(datasets):
    source, root, _, cfg = datasets
    env = PlaceEnv(PLACED, obs_type="state")
    try:
        env.reset(seed=SOURCE_SEED)
        source_frame = reference_frame(env, "place")
        source_area = env.target_area().center
        augmenter = DemoAugmenter(env, "place", source, cfg.augment)
        info, saved_actions = _episodes(root)[0]
        generated = augmenter.generate(info["seed"] - NEW_SEED, info["seed"], max_steps=240)
        new_frame = reference_frame(env, "place")
        # place's object-centric frame is the target area: it moved with the table (the held object's
        # start in the hand is the same for every seed at this fixed station)
        assert np.linalg.norm(env.target_area().center - source_area) > 1e-3
        assert np.linalg.norm((source_frame.inverse() @ new_frame).translation()) > 1e-3
        # same source, same seed => the same episode as the recorded one, action for action
        np.testing.assert_array_equal(np.stack([f["action"] for f in generated.frames]), saved_actions)
    finally:
        env.close()


def test_a_bad_source_root_is_a_one_line_error(datasets, tmp_path, capsys):
    _, _, _, cfg = datasets
    bad = replace(cfg, root=tmp_path / "out", augment=AugmentConfig(source_root=tmp_path / "missing"))
    with pytest.raises(SourceDatasetError, match=re.escape("augment.source_root=")):
        record(bad)
    assert not (tmp_path / "out").exists()
    argv = ["--skill=place", "--source=augmented", f"--augment.source_root={tmp_path / 'missing'}",
            f"--root={tmp_path / 'out'}"]  # fmt: skip
    assert cli_main(["record", *argv]) == 1  # the CLI turns the verb's error into one line
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "augment.source_root=" in err, err


def test_transit_is_a_smooth_straight_line_ending_at_the_target():
    start = mink.SE3.from_rotation_and_translation(mink.SO3.identity(), np.zeros(3))
    end = mink.SE3.from_rotation_and_translation(mink.SO3.from_z_radians(0.5), np.array([0.1, -0.2, 0.05]))
    poses = transit(start, end, 10)
    assert len(poses) == 10
    np.testing.assert_allclose(poses[-1].translation(), end.translation(), atol=1e-12)
    np.testing.assert_allclose(poses[-1].rotation().as_matrix(), end.rotation().as_matrix(), atol=1e-12)
    steps = np.diff([np.zeros(3)] + [p.translation() for p in poses], axis=0)
    directions = steps / np.linalg.norm(steps, axis=1, keepdims=True)
    np.testing.assert_allclose(directions, np.tile(directions[0], (10, 1)), atol=1e-9)  # straight
    lengths = np.linalg.norm(steps, axis=1)
    assert lengths[0] < lengths[4] and lengths[-1] < lengths[5]  # eases in and out


GRASP = {
    "skill": "grasp",
    "object": "bottle",
    "cameras": ["head"],
    "width": 32,
    "height": 32,
    "progress": False,
}


def test_grasp_augmented_episodes_lift_the_moved_bottle_when_replayed(tmp_path):
    source_cfg = RecordConfig(**GRASP, episodes=1, seed=SOURCE_SEED, root=tmp_path / "source")
    assert record(source_cfg).saved == 1  # the grasp expert's seed 0 lifts the bottle (bench/experts.py)
    augment = AugmentConfig(source_root=tmp_path / "source", per_source=PER_SOURCE)
    out = tmp_path / "augmented"
    cfg = RecordConfig(**GRASP, source="augmented", seed=NEW_SEED, root=out, augment=augment)
    summary = record(cfg)  # a collection root stands for its grasp_bottle dataset
    assert summary.attempted == PER_SOURCE and summary.saved == summary.successes >= 1, summary.line()
    root = dataset_root(cfg)
    dataset = LeRobotDataset("roboassist/grasp_bottle", root=root)
    table = dataset.hf_dataset.with_format("numpy")
    episode, action = np.asarray(table["episode_index"]), np.stack(table["action"])
    env = GraspEnv("bottle", obs_type="state")
    try:
        env.reset(seed=SOURCE_SEED)
        source_spot = env.data.body(env.scene.objects["bottle"].body).xpos.copy()
        for info in read_episode_infos(root, dataset.meta.total_episodes):
            assert info["source"] == "augmented" and info["extra"]["source_seed"] == SOURCE_SEED
            env.reset(seed=info["seed"])
            spot = env.data.body(env.scene.objects["bottle"].body).xpos.copy()
            assert np.linalg.norm(spot[:2] - source_spot[:2]) > 0.005  # a new bottle position
            success = [env.step(a)[2] for a in action[episode == info["episode_index"]]]
            assert success[-1] and not any(success[:-1])
    finally:
        env.close()


def test_the_lift_segment_is_a_world_displacement_from_where_the_grasp_ended():
    """A source that lifts 5 cm while drifting 2 cm forward, carried into a frame turned a quarter turn:
    the grasp turns with the frame, the lift keeps the source's robot-frame displacement (forward and
    up) from the carried grasp; object-relative, the drift would have turned sideways."""
    points = [(0.3, -0.1, 0.2), (0.3, -0.1, 0.1), (0.3, -0.1, 0.1), (0.31, -0.1, 0.12), (0.32, -0.1, 0.15)]
    poses = [mink.SE3.from_rotation_and_translation(mink.SO3.identity(), np.array(p)) for p in points]
    source = SourceEpisode(0, 0, "bottle", np.zeros((5, 13), np.float32))
    demo = SegmentedDemo(source, mink.SE3.identity(), tuple(poses), np.zeros((5, 6)), relative_start=1,
                         event=1, world_start=2)  # fmt: skip
    turn = mink.SE3.from_rotation_and_translation(
        mink.SO3.from_z_radians(np.pi / 2), np.array([0.0, 0.05, 0])
    )
    carried = carried_poses(demo, turn)
    assert len(carried) == 4  # from the object-relative segment's first step on
    for k in (1, 2):  # object-relative: carried into the new frame
        np.testing.assert_allclose(carried[k - 1].translation(), (turn @ poses[k]).translation(), atol=1e-12)
    grasp = carried[1]
    for k in (3, 4):  # the lift: the source's displacement since its first step, in robot-frame axes
        lifted = grasp.translation() + poses[k].translation() - poses[2].translation()
        np.testing.assert_allclose(carried[k - 1].translation(), lifted, atol=1e-12)
        np.testing.assert_allclose(carried[k - 1].rotation().as_matrix(), grasp.rotation().as_matrix(),
                                   atol=1e-12)  # fmt: skip
        assert np.linalg.norm(carried[k - 1].translation() - (turn @ poses[k]).translation()) > 0.01


def test_lift_start_is_after_the_hand_stops_changing():
    hand = np.zeros((8, 6))
    hand[3:] = 0.5
    hand[5:] = 1.0  # closes over steps 3-5, then constant
    assert lift_start(hand, event=2) == 5
    assert lift_start(hand, event=6) is None  # nothing left after the closing
    assert lift_start(np.zeros((8, 6)), event=2) == 3  # a hand that never changes: right after contact


def test_a_scene_takes_only_the_sources_of_its_own_grasp_variant():
    """The syringe is pinched two ways, chosen from its turn (the claw, or the lateral pinch where the
    claw's palm turn is out of reach): a source of one grasp re-targeted to the other's scene would put
    the palm out of reach. Seeds 1 and 8 are a claw and a lateral scene (tests/data/test_grasp_expert.py)."""
    env = GraspEnv("syringe", obs_type="state")
    try:
        variants = []
        for seed in (1, 8):
            env.reset(seed=seed)
            variants.append(grasp_variant(env, "grasp"))
        assert variants == [0, 1]
        env.reset(seed=0)
        assert grasp_variant(env, "place") == 0
    finally:
        env.close()
    demos = [
        SegmentedDemo(SourceEpisode(i, i, "syringe", np.zeros((2, 13))), mink.SE3.identity(), (),
                      np.zeros((2, 6)), relative_start=0, event=0, variant=v)
        for i, v in enumerate([0, 1, 0])
    ]  # fmt: skip
    assert [d.source.index for d in demos_of_variant(demos, 0)] == [0, 2]
    assert [d.source.index for d in demos_of_variant(demos, 1)] == [1]
    assert [d.source.index for d in demos_of_variant(demos, 2)] == [0, 1, 2]  # none of it: all
