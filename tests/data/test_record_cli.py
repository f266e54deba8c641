"""`roboassist record` / `build-corpus` / `dataset`: real recordings of the small recipe, read back with
stock LeRobot, replayed in sim, killed for real, resumed, inspected."""

import _thread
import json
import shutil
import signal
import threading
import time
from pathlib import Path

import numpy as np
import pytest
import rerun as rr
from lerobot.datasets.lerobot_dataset import LeRobotDataset

from roboassist_vla.cli import main as cli_main
from roboassist_vla.data.collection import (
    RecordConfig,
    expert_class,
    make_env,
    record,
    repo_id,
)
from roboassist_vla.data.episode_log import SIDECAR, read_episode_infos
from roboassist_vla.data.exceptions import DataError
from roboassist_vla.data.instructions import instruction
from roboassist_vla.data.manifest import write_manifest
from roboassist_vla.data.recipes import load_recipe
from roboassist_vla.envs.layout import ActionLayout
from roboassist_vla.scripts.build_corpus import BuildCorpusConfig, build_corpus
from roboassist_vla.scripts.dataset import write_episode_rrd
from roboassist_vla.viz.rrd_summary import logged_rows

SMALL = Path(__file__).resolve().parents[2] / "datasets" / "small.yaml"
RECIPE = load_recipe(SMALL)
CHUNK = 8  # action chunk length of the delta_timestamps check
CODEC_TOLERANCE = 8.0  # mean |decoded - rendered| per frame, 0-255 levels (AV1 at 32x32 gives 2-5)


def _available(skill: str) -> bool:
    try:
        expert_class(skill)
    except DataError:
        return False
    return True


SKILLS = [c.skill for c in RECIPE.datasets]
AVAILABLE = [s for s in SKILLS if _available(s)]


@pytest.fixture(scope="module")
def corpus(tmp_path_factory):
    root = tmp_path_factory.mktemp("corpus")
    summaries = build_corpus(BuildCorpusConfig(recipe=SMALL, root=root, skills=AVAILABLE, progress=False))
    return root, {s.repo_id: s for s in summaries}


def _skill_config(skill: str) -> RecordConfig:
    if skill not in AVAILABLE:
        pytest.skip(f"the {skill} expert is not available yet")
    return next(c for c in RECIPE.datasets if c.skill == skill)


def _open(root: Path, cfg: RecordConfig, **kwargs) -> LeRobotDataset:
    rid = repo_id(cfg.skill, cfg.object)
    return LeRobotDataset(rid, root=root / rid, **kwargs)


@pytest.mark.parametrize("skill", SKILLS)
def test_small_recipe_loads_with_stock_lerobot_with_action_chunks(corpus, skill):
    cfg = _skill_config(skill)
    root, summaries = corpus
    summary = summaries[repo_id(cfg.skill, cfg.object)]
    assert summary.saved == summary.attempted == cfg.episodes == 2 and not summary.interrupted
    deltas = [i / cfg.fps for i in range(CHUNK)]
    ds = _open(root, cfg, delta_timestamps={"action": deltas})
    layout = ActionLayout()
    assert ds.fps == cfg.fps and ds.num_episodes == 2 and ds.num_frames == summary.frames
    assert ds.features["action"]["names"] == list(layout.action_features())
    assert ds.features["observation.state"]["names"] == list(layout.state_features())
    infos = read_episode_infos(ds.root, ds.num_episodes)
    assert [i["seed"] for i in infos] == [cfg.seed, cfg.seed + 1]
    for episode, info in enumerate(infos):
        start = int(ds.meta.episodes["dataset_from_index"][episode])
        stop = int(ds.meta.episodes["dataset_to_index"][episode])
        assert stop - start == info["extra"]["steps"] <= cfg.max_steps
        assert info["source"] == "scripted" and info["object"] == cfg.object
        assert isinstance(info["success"], bool)
        item = ds[start]
        assert item["task"] == instruction(skill, cfg.object, info["seed"]) == info["extra"]["task"]
        assert item["action"].shape == (CHUNK, layout.action_dim)
        assert item["observation.state"].shape == (layout.state_dim,)
        for camera in cfg.cameras:
            assert item[f"observation.images.{camera}"].shape == (3, cfg.height, cfg.width)
        last = ds[stop - 1]  # the chunk runs past the episode's end: padded, flagged
        assert last["action_is_pad"].tolist() == [False] + [True] * (CHUNK - 1)
        # the chunk at t is the recorded actions t..t+7
        chunk = ds[start]["action"].numpy()
        assert np.array_equal(chunk[3], ds.hf_dataset[start + 3]["action"].numpy())


@pytest.mark.parametrize("skill", SKILLS)
def test_decoded_frames_equal_re_rendered_frames_of_the_replayed_episode(corpus, skill):
    cfg = _skill_config(skill)
    root, _ = corpus
    ds = _open(root, cfg)
    episode = 1
    seed = read_episode_infos(ds.root, ds.num_episodes)[episode]["seed"]
    start = int(ds.meta.episodes["dataset_from_index"][episode])
    stop = int(ds.meta.episodes["dataset_to_index"][episode])
    env = make_env(cfg)
    try:
        obs, _ = env.reset(seed=seed)
        first = {camera: obs["pixels"][camera].astype(float) for camera in cfg.cameras}
        motion = 0.0  # how far the views move during the episode, same units as the codec error
        for index in range(start, stop):
            item = ds[index]
            # Replay from the seed reproduces the recorded state exactly: same physics, same actions.
            assert np.array_equal(item["observation.state"].numpy(), obs["agent_pos"]), index
            for camera in cfg.cameras:
                rendered = obs["pixels"][camera]
                decoded = (item[f"observation.images.{camera}"].numpy() * 255.0).transpose(1, 2, 0)
                error = np.abs(decoded - rendered).mean()
                assert error < CODEC_TOLERANCE, (camera, index - start, error)
                motion = max(motion, float(np.abs(rendered - first[camera]).mean()))
            obs, *_ = env.step(item["action"].numpy())
        # The tolerance separates frames: some view moved by far more than the codec's error.
        assert motion > 2 * CODEC_TOLERANCE
    finally:
        env.close()


def test_failures_are_dropped_unless_kept(tmp_path):
    # Three control steps cannot lift anything: both episodes fail, none is saved, no dataset is left.
    cfg = RecordConfig(object="bottle", episodes=2, cameras=["head"], width=32, height=32, max_steps=3,
                       root=tmp_path, progress=False)  # fmt: skip
    summary = record(cfg)
    assert (summary.attempted, summary.failed, summary.saved) == (2, 2, 0)
    assert not (tmp_path / "roboassist").exists()
    assert "saved 0 episodes" in summary.line() and "2 failed" in summary.line()


def test_summary_and_viz_show_episodes_and_metadata(corpus, capsys):
    root, summaries = corpus
    assert cli_main(["dataset", "summary", f"--root={root}"]) == 0
    table = capsys.readouterr().out
    for rid, summary in summaries.items():
        row = next(line for line in table.splitlines() if line.startswith(rid))
        assert row.split()[1:3] == ["2", str(summary.frames)]
        assert f"scripted {summary.successes}/2" in row
    cfg = _skill_config("grasp")
    rid = repo_id(cfg.skill, cfg.object)
    rrd = root / "viz.rrd"
    frames = write_episode_rrd(root / rid, rid, 0, rrd)
    rows = logged_rows(rrd)
    for camera in cfg.cameras:
        assert rows[f"/cameras/{camera}"] == frames
    assert rows["/robot/joints/right_elbow_joint/q"] == frames and rows["/action/right_hand_index"] == frames
    static = {c.entity_path for c in rr.experimental.RrdReader(rrd).stream() if c.is_static}
    assert "/episode/metadata" in static
    # The same through the CLI verb, for the second episode.
    out = root / "viz_cli.rrd"
    args = [f"--root={root}", f"--repo_id={rid}", "--episode=1", f"--output={out}"]
    assert cli_main(["viz", "dataset", *args]) == 0
    assert f"{rid} episode 1:" in capsys.readouterr().out
    assert logged_rows(out)["/robot/joints/right_elbow_joint/q"] > 0


def test_stock_lerobot_dataset_viz_opens_our_dataset(corpus, tmp_path):
    from lerobot.scripts.lerobot_dataset_viz import visualize_dataset

    root, _ = corpus
    cfg = _skill_config("grasp")
    ds = _open(root, cfg)
    path = visualize_dataset(ds, episode_index=0, save=True, output_dir=tmp_path, mode="local")
    rows = logged_rows(path)
    frames = int(ds.meta.episodes["dataset_to_index"][0])
    # rr.save() after logging (the stock tool's order) writes a footer-less file whose scan can
    # repeat chunks, so count at least one row per frame for every stream.
    for stream in (*(f"/{key}" for key in ds.meta.camera_keys), "/action", "/state"):
        assert rows[stream] >= frames, stream


def _lines(path: Path) -> int:
    return len(path.read_text().splitlines()) if path.is_file() else 0


def test_existing_or_mismatching_dataset_is_refused_in_one_line(corpus, capsys):
    root, _ = corpus
    cfg = _skill_config("grasp")
    base = ["record", f"--object={cfg.object}", f"--root={root}", "--height=32", "--progress=false"]
    assert cli_main([*base, "--width=32"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "already exists" in err[0] and "--resume=true" in err[0]
    assert cli_main([*base, "--width=48", "--resume=true"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "observation.images.global.shape" in err[0]


def test_a_dataset_with_bare_joint_names_upgrades_and_then_resumes(corpus, tmp_path, capsys):
    root, _ = corpus
    cfg = _skill_config("grasp")
    rid = repo_id(cfg.skill, cfg.object)
    old = tmp_path / rid
    shutil.copytree(root / rid, old)
    info_path = old / "meta" / "info.json"
    info = json.loads(info_path.read_text())  # as the recorder wrote it before the motor names
    layout = ActionLayout()
    info["features"]["observation.state"]["names"] = list(layout.state_names())
    info["features"]["action"]["names"] = list(layout.action_names())
    info_path.write_text(json.dumps(info, indent=4))
    write_manifest(old)
    args = [f"--object={cfg.object}", f"--root={tmp_path}", "--cameras=[global,head,wrist]", "--width=32",
            "--height=32", "--progress=false", "--resume=true", f"--episodes={cfg.episodes}"]  # fmt: skip
    assert cli_main(["record", *args]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "roboassist dataset upgrade" in err[0], err
    assert cli_main(["dataset", "upgrade", f"--root={tmp_path}"]) == 0
    assert "renamed" in capsys.readouterr().out
    assert cli_main(["dataset", "verify", f"--root={tmp_path}"]) == 0
    ds = LeRobotDataset(rid, root=old)
    assert ds.features["observation.state"]["names"] == list(layout.state_features())
    assert cli_main(["record", *args]) == 0  # every seed already recorded: resumes, records nothing


def test_bad_values_and_unavailable_sources_are_one_line_errors(tmp_path, capsys):
    for args, named in [
        (["--skill=fly"], "skill='fly'"),
        (["--object=scalpel"], "object='scalpel'"),
        (["--skill=grasp"], "object=None"),
        (["--object=bottle", "--width=16"], "width=16"),
        (["--object=bottle", "--cameras=[head,nose]"], "cameras='nose'"),
        # Two-hand classes are teleoperated now: without a keyboard or a key script it is one line.
        (["--object=surgical_drape", "--source=teleop"], "teleop.source='auto'"),
        (
            ["--object=aluminum_box", "--source=augmented", f"--augment.source_root={tmp_path}"],
            "object='aluminum_box'",
        ),
    ]:
        assert cli_main(["record", *args, f"--root={tmp_path}"]) == 1, args
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and named in err[0], (args, err)
    assert not any(tmp_path.iterdir())


def test_ctrl_c_stops_cleanly_keeping_saved_episodes(tmp_path, capsys):
    root = tmp_path / "roboassist" / "grasp_bottle"

    def interrupt_after_first_episode() -> None:
        deadline = time.monotonic() + 120
        while _lines(root / SIDECAR) < 1 and time.monotonic() < deadline:
            time.sleep(0.02)
        _thread.interrupt_main()  # what Ctrl-C does: KeyboardInterrupt in the main thread

    # A runner started in the background by a non-interactive shell inherits SIGINT ignored, and then
    # interrupt_main() does nothing: give Ctrl-C its default meaning for this test.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        threading.Thread(target=interrupt_after_first_episode, daemon=True).start()
        status = cli_main(["record", "--object=bottle", "--episodes=20", "--cameras=[head]", "--width=32",
                           "--height=32", "--max_steps=20", "--keep_failures=true", f"--root={tmp_path}",
                           "--progress=false"])  # fmt: skip
    finally:
        signal.signal(signal.SIGINT, previous)
    assert status == 130
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "interrupted" in err[0] and "--resume=true" in err[0]
    saved = json.loads((root / "meta" / "info.json").read_text())["total_episodes"]
    assert 1 <= saved < 20
    assert LeRobotDataset("roboassist/grasp_bottle", root=root).num_episodes == saved
