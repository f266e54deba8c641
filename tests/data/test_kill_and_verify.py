"""A real `roboassist record` killed with SIGKILL while its encoder workers run, resumed, then
damaged on disk: nothing left running, no partial file, earlier episodes byte-identical, and every
kind of damage named in one line by `dataset verify`, `summary` and `viz` (exit 1)."""

import hashlib
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pyarrow.parquet as pq
import pytest
from lerobot.datasets.lerobot_dataset import LeRobotDataset

from roboassist_vla.cli import main as cli_main
from roboassist_vla.data.episode_log import SIDECAR, read_episode_infos
from roboassist_vla.data.manifest import MANIFEST
from roboassist_vla.data.verify import verify_dataset

REPO = "roboassist/grasp_bottle"
# Three cameras: LeRobot encodes them in a process pool, the workers a kill used to leave behind.
ARGS = ["record", "--object=bottle", "--episodes=2", "--seed=3", "--width=32", "--height=32",
        "--max_steps=8", "--keep_failures=true", "--progress=false"]  # fmt: skip
CAMERAS = ("global", "head", "wrist")
EPISODE_0 = ("data/chunk-000/file-000.parquet", "meta/episodes/chunk-000/file-000.parquet",
             *(f"videos/observation.images.{c}/chunk-000/file-000.mp4" for c in CAMERAS))  # fmt: skip


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _saved(root: Path) -> int:
    sidecar = root / SIDECAR
    return len(sidecar.read_text().splitlines()) if sidecar.is_file() else 0


def _alive(processes: list[psutil.Process]) -> list[int]:
    alive = []
    for p in processes:
        try:
            if p.is_running() and p.status() != psutil.STATUS_ZOMBIE:
                alive.append(p.pid)
        except psutil.NoSuchProcess:
            pass
    return alive


@pytest.fixture(scope="module")
def killed_and_resumed(tmp_path_factory):
    """Kill -9 during the second episode's video encoding, then resume with the same command."""
    base = tmp_path_factory.mktemp("killed")
    root = base / REPO
    args = [*ARGS, f"--root={base}"]
    proc = subprocess.Popen([sys.executable, "-m", "roboassist_vla.cli", *args],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)  # fmt: skip
    parent = psutil.Process(proc.pid)
    workers: list[psutil.Process] = []
    deadline = time.monotonic() + 240
    while proc.poll() is None and time.monotonic() < deadline:
        children = parent.children(recursive=True)
        if _saved(root) >= 1 and len(children) >= 2:  # episode 0 saved, episode 1 being encoded
            workers = children
            break
        time.sleep(0.005)
    before = {rel: _sha(root / rel) for rel in EPISODE_0} if workers else {}
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=30)
    assert workers, f"never saw the encoder workers; stderr: {proc.stderr.read()[-2000:]}"
    time.sleep(1.0)  # the kernel's parent-death signal is asynchronous
    survivors = _alive(workers)
    assert cli_main([*args, "--resume=true"]) == 0
    return root, before, survivors


def test_kill_minus_9_leaves_no_process_and_resume_leaves_no_partial_file(killed_and_resumed):
    root, _, survivors = killed_and_resumed
    assert survivors == []
    assert list(root.glob("tmp*")) == []  # LeRobot's half-encoded videos of the killed episode
    assert [p for p in root.rglob("*") if p.is_file() and "images" in p.relative_to(root).parts] == []
    assert (root / MANIFEST).is_file()


def test_resume_keeps_earlier_episodes_byte_identical(killed_and_resumed):
    root, before, _ = killed_and_resumed
    assert {rel: _sha(root / rel) for rel in EPISODE_0} == before
    ds = LeRobotDataset(REPO, root=root)
    assert ds.num_episodes == 2 and ds.num_frames == 16
    assert [r["seed"] for r in read_episode_infos(root, 2)] == [3, 4]
    report = verify_dataset(root)
    assert report.ok and report.checksums and report.videos_decoded == 2 * 3 * 2, report.problems


def _damaged(tmp_path: Path, killed_and_resumed, damage) -> Path:
    base = tmp_path / "copy"
    shutil.copytree(killed_and_resumed[0], base / REPO, copy_function=shutil.copy2)
    damage(base / REPO)
    return base


def _truncate(rel: str, size: int):
    return lambda root: os.truncate(root / rel, size)


def _random_bytes(rel: str):
    return lambda root: (root / rel).write_bytes(os.urandom(4000))


def _overwrite_200_bytes(rel: str):
    """200 bytes overwritten where the file still loads, with other values (parquet has no checksums)."""

    def damage(root: Path) -> None:
        path = root / rel
        original, table = path.read_bytes(), pq.read_table(path)
        for offset in range(4, len(original) - 200, 16):
            path.write_bytes(original[:offset] + b"\x07" * 200 + original[offset + 200 :])
            try:
                if not pq.read_table(path).equals(table):
                    return
            except Exception:  # the reader noticed at this offset: try the next
                continue
        raise AssertionError("no offset loads silently")

    return damage


DATA_0, DATA_1 = "data/chunk-000/file-000.parquet", "data/chunk-000/file-001.parquet"
EPISODES_0 = "meta/episodes/chunk-000/file-000.parquet"
HEAD_1 = "videos/observation.images.head/chunk-000/file-001.mp4"
DAMAGE = {
    "truncated data parquet": (_truncate(DATA_1, 3000), f"{DATA_1} (episode 1)"),
    "random episodes metadata": (_random_bytes(EPISODES_0), EPISODES_0),
    "200 overwritten bytes": (
        _overwrite_200_bytes(DATA_0),
        f"{DATA_0} (episode 0): changed since it was saved",
    ),
    "truncated video": (_truncate(HEAD_1, 400), f"{HEAD_1} (episode 1)"),
}


@pytest.mark.parametrize("kind", list(DAMAGE))
def test_damage_is_one_line_naming_file_and_episode(kind, tmp_path, killed_and_resumed, capsys):
    damage, named = DAMAGE[kind]
    base = _damaged(tmp_path, killed_and_resumed, damage)
    if kind == "200 overwritten bytes":
        table = pq.read_table(base / REPO / "data/chunk-000/file-000.parquet")  # loads, silently changed
        assert table.num_rows == 8
    assert cli_main(["dataset", "verify", f"--root={base}"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert err and all(line.startswith("roboassist dataset verify: error: ") for line in err)
    assert any(named in line for line in err), err
    assert cli_main(["dataset", "summary", f"--root={base}"]) == 1
    captured = capsys.readouterr()
    assert any(named in line for line in captured.err.splitlines())
    assert "1 of 1 datasets damaged" in captured.out
    viz = ["viz", "dataset", f"--root={base}", f"--repo_id={REPO}", f"--output={tmp_path / 'x.rrd'}"]
    assert cli_main(viz) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("roboassist viz dataset: error: dataset "), err
    assert "damaged" in err[0]
    # Resuming onto damaged data is refused in one line, before any simulation; nothing is deleted.
    files = sorted(p for p in (base / REPO).rglob("*") if p.is_file())
    assert cli_main([*ARGS, f"--root={base}", "--resume=true"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "damaged" in err[0], err
    assert sorted(p for p in (base / REPO).rglob("*") if p.is_file()) == files
