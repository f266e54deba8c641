"""`roboassist dataset <summary|viz>`: inspect recorded LeRobot datasets.

    roboassist dataset summary --root=outputs/datasets
    roboassist dataset viz --root=outputs/datasets --repo_id=roboassist/grasp_bottle --episode=0

``summary`` prints, for every dataset under ``--root``: episodes, frames, disk size (total and per
episode) and the success rate per source (from the episode metadata). ``viz`` writes one episode to a
Rerun ``.rrd`` file (headless; open it with ``rerun FILE``): the decoded camera streams under
``cameras/<name>``, the state per joint under ``robot/joints/<joint>/q`` (rad), the action per entry
under ``action/<name>`` and the episode's metadata (task, seed, object, source, success) as a text
document under ``episode/metadata``. The stock viewer opens the same files:
``lerobot-dataset-viz --repo-id R --root <root>/R --episode-index 0 --save 1 --output-dir V``.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import draccus

from roboassist_vla.paths import outputs_root

SUBCOMMANDS = ("summary", "viz")


@dataclass
class SummaryConfig:
    # collection root (or one dataset's folder)
    root: Path = field(default_factory=lambda: outputs_root() / "datasets")


@dataclass
class VizConfig:
    # collection root; the dataset is <root>/<repo_id>
    root: Path = field(default_factory=lambda: outputs_root() / "datasets")
    repo_id: str = "roboassist/grasp_bottle"
    episode: int = 0
    # the .rrd to write (default: <outputs>/viz/<repo name>_episode_<episode>.rrd)
    output: Path | None = None


def run_summary(cfg: SummaryConfig) -> int:
    from roboassist_vla.data.summary import find_datasets, format_table, summarize

    roots = find_datasets(cfg.root)
    if not roots:
        print(f"roboassist dataset summary: error: root={str(cfg.root)!r}: no LeRobot dataset under it",
              file=sys.stderr)  # fmt: skip
        return 1
    base = Path(cfg.root)
    summaries = [summarize(r, None if r == base else str(r.relative_to(base))) for r in roots]
    print(format_table(summaries))
    return 0


def write_episode_rrd(dataset_root: Path, repo_id: str, episode: int, output: Path) -> int:
    """Log one episode of the dataset at ``dataset_root`` to ``output``; returns its frame count."""
    import rerun as rr
    import torch
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    from roboassist_vla.data.episode_log import read_episode_infos
    from roboassist_vla.sim.exceptions import ConfigError
    from roboassist_vla.viz.rerun_logger import RolloutLogger

    ds = LeRobotDataset(repo_id, root=dataset_root)
    if not 0 <= episode < ds.num_episodes:
        raise ConfigError("episode", episode, f"an episode index in [0, {ds.num_episodes})")
    record = next((r for r in read_episode_infos(dataset_root, ds.num_episodes)
                   if r["episode_index"] == episode), {})  # fmt: skip
    start = int(ds.meta.episodes["dataset_from_index"][episode])
    stop = int(ds.meta.episodes["dataset_to_index"][episode])
    state_names = ds.features["observation.state"]["names"]
    action_names = ds.features["action"]["names"]
    cameras = [key.removeprefix("observation.images.") for key in ds.meta.camera_keys]
    first = ds[start]
    meta = {"dataset": repo_id, "episode": episode, "task": first["task"], "frames": stop - start,
            "fps": ds.fps, **{k: v for k, v in record.items() if k != "episode_index"}}  # fmt: skip
    with RolloutLogger("roboassist_dataset", rrd_path=output, recording_id=f"{repo_id}/{episode}") as log:
        text = "\n".join(f"- **{key}**: {value}" for key, value in meta.items())
        log.stream.log("episode/metadata", rr.TextDocument(text, media_type="text/markdown"), static=True)
        for index in range(start, stop):
            item = ds[index]
            log.set_time(float(item["timestamp"]), int(item["frame_index"]))
            log.log_images({
                c: (item[f"observation.images.{c}"] * 255).round().to(torch.uint8).permute(1, 2, 0).numpy()
                for c in cameras
            })  # fmt: skip
            log.log_joints(state_names, item["observation.state"].numpy())
            for name, value in zip(action_names, item["action"].tolist(), strict=True):
                log.log_scalar(f"action/{name}", value)
    return stop - start


def run_viz(cfg: VizConfig) -> int:
    default = outputs_root() / "viz" / f"{cfg.repo_id.replace('/', '_')}_episode_{cfg.episode}.rrd"
    output = cfg.output or default
    dataset_root = Path(cfg.root) / cfg.repo_id
    if not (dataset_root / "meta" / "info.json").is_file():
        print(f"roboassist dataset viz: error: repo_id={cfg.repo_id!r}: no dataset at {dataset_root}",
              file=sys.stderr)  # fmt: skip
        return 1
    frames = write_episode_rrd(dataset_root, cfg.repo_id, cfg.episode, output)
    print(f"{cfg.repo_id} episode {cfg.episode}: {frames} frames -> {output} (open with: rerun {output})")
    return 0


def usage() -> str:
    lines = ["usage: roboassist dataset <summary|viz> [--flag=value ...]", ""]
    for name, config in (("summary", SummaryConfig), ("viz", VizConfig)):
        flags = " ".join(f"--{f}=..." for f in config.__dataclass_fields__)
        lines.append(f"  {name:8s} {flags}")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    args = list(argv or [])
    if not args or args[0] in ("-h", "--help", "help"):
        print(usage())
        return 0
    command, rest = args[0], args[1:]
    if command == "summary":
        return run_summary(draccus.parse(SummaryConfig, args=rest, prog="roboassist dataset summary"))
    if command == "viz":
        return run_viz(draccus.parse(VizConfig, args=rest, prog="roboassist dataset viz"))
    print(f"roboassist dataset: unknown subcommand {command!r}; expected one of: {', '.join(SUBCOMMANDS)}",
          file=sys.stderr)  # fmt: skip
    return 2
