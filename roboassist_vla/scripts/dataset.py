"""`roboassist dataset <summary|verify|upgrade|viz>`: inspect recorded LeRobot datasets.

    roboassist dataset summary --root=outputs/datasets
    roboassist dataset verify --root=outputs/datasets
    roboassist dataset upgrade --root=outputs/datasets
    roboassist dataset viz --root=outputs/datasets --repo_id=roboassist/grasp_bottle --episode=0

``verify`` checks every dataset under ``--root`` as :mod:`roboassist_vla.data.verify` describes (every
Parquet read, episodes against the metadata, first and last frame of every video, the checksums the
recorder wrote) and prints one line per dataset and per problem, naming the file and its episodes;
exit status 1 when anything is wrong. ``summary`` runs the same checks, then prints, for every dataset:
episodes, frames, disk size (total and per episode) and the success rate per source (from the episode
metadata). ``upgrade`` verifies every dataset, then renames the bare ``observation.state`` / ``action``
element names of datasets recorded before LeRobot's motor names (:mod:`roboassist_vla.data.feature_names`).
``viz`` checks its dataset the same way, then writes one episode to a
Rerun ``.rrd`` file (headless; open it with ``rerun FILE``): the decoded camera streams under
``cameras/<name>``, the state per joint under ``robot/joints/<joint>/q`` (rad), the action per entry
under ``action/<name>`` and the episode's metadata (task, seed, object, source, success) as a text
document under ``episode/metadata``. The stock viewer opens the same files:
``lerobot-dataset-viz --repo-id R --root <root>/R --episode-index 0 --save 1 --output-dir V``.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from roboassist_vla.data.feature_names import upgrade_feature_names
from roboassist_vla.data.summary import find_datasets, format_table, summarize
from roboassist_vla.data.verify import VerifyReport, require_whole, verify_dataset
from roboassist_vla.envs.layout import POSITION_SUFFIX, VELOCITY_SUFFIX
from roboassist_vla.errors import PathFieldError, UsageError
from roboassist_vla.paths import outputs_root
from roboassist_vla.scripts.checks import input_dir, output_file, parse_config


@dataclass
class SummaryConfig:
    # collection root (or one dataset's folder)
    root: Path = field(default_factory=lambda: outputs_root() / "datasets")


@dataclass
class VerifyConfig:
    # collection root (or one dataset's folder)
    root: Path = field(default_factory=lambda: outputs_root() / "datasets")


@dataclass
class UpgradeConfig:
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


def _datasets(root: Path) -> list[Path]:
    input_dir("root", root)
    roots = find_datasets(root)
    if not roots:
        raise PathFieldError("root", str(root), "a folder holding LeRobot datasets (none under it)")
    return roots


def _verified(root: Path, command: str) -> list[VerifyReport]:
    """Verify every dataset under ``root``; each problem is printed as its own line on stderr."""
    reports = [verify_dataset(r) for r in _datasets(root)]
    for report in reports:
        for problem in report.problems:
            print(f"roboassist dataset {command}: error: {report.root}: {problem.line()}", file=sys.stderr)
    return reports


def run_verify(cfg: VerifyConfig) -> int:
    reports = _verified(Path(cfg.root), "verify")
    for report in reports:
        print(report.line())
    return 0 if all(r.ok for r in reports) else 1


def run_upgrade(cfg: UpgradeConfig) -> int:
    """Rename every dataset's bare element names to LeRobot's motor names (``.pos`` / ``.vel``)."""
    reports = _verified(Path(cfg.root), "upgrade")
    if not all(r.ok for r in reports):
        return 1  # a damaged dataset is left as it is: renaming would bless it in the manifest
    for report in reports:
        changed = upgrade_feature_names(report.root)
        print(f"{report.root}: {'renamed to .pos/.vel names' if changed else 'already has .pos/.vel names'}")
    return 0


def run_summary(cfg: SummaryConfig) -> int:
    base = Path(cfg.root)
    reports = _verified(base, "summary")
    readable = [r.root for r in reports if r.ok]
    summaries = [summarize(r, None if r == base else str(r.relative_to(base))) for r in readable]
    print(format_table(summaries))
    damaged = [r for r in reports if not r.ok]
    if damaged:
        print(f"{len(damaged)} of {len(reports)} datasets damaged (left out of the table): "
              f"{', '.join(str(r.root) for r in damaged)}")  # fmt: skip
    return 1 if damaged else 0


def _motor(feature_name: str) -> str:
    return feature_name.removesuffix(POSITION_SUFFIX).removesuffix(VELOCITY_SUFFIX)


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
    # Entity paths name the motor; its .pos / .vel unit suffix is the scalar's meaning, not a path part.
    state_names = [_motor(n) for n in ds.features["observation.state"]["names"]]
    action_names = [_motor(n) for n in ds.features["action"]["names"]]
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
    output = output_file("output", cfg.output or default)
    dataset_root = input_dir("root", cfg.root) / cfg.repo_id
    if not (dataset_root / "meta" / "info.json").is_file():
        raise PathFieldError("repo_id", cfg.repo_id, f"a dataset under the root (none at {dataset_root})")
    require_whole(dataset_root)  # damaged data: one line naming the file, not a reader's traceback
    frames = write_episode_rrd(dataset_root, cfg.repo_id, cfg.episode, output)
    print(f"{cfg.repo_id} episode {cfg.episode}: {frames} frames -> {output} (open with: rerun {output})")
    return 0


Subcommands = Mapping[str, tuple[type, Callable[[Any], int]]]
SUBCOMMANDS: Subcommands = {
    "summary": (SummaryConfig, run_summary),
    "verify": (VerifyConfig, run_verify),
    "upgrade": (UpgradeConfig, run_upgrade),
    "viz": (VizConfig, run_viz),
}


def usage(verb: str, subcommands: Subcommands) -> str:
    lines = [f"usage: roboassist {verb} <{'|'.join(subcommands)}> [--flag=value ...]", ""]
    for name, (config, _) in subcommands.items():
        flags = " ".join(f"--{f}=..." for f in config.__dataclass_fields__)
        lines.append(f"  {name:8s} {flags}")
    return "\n".join(lines)


def run_subcommand(verb: str, subcommands: Subcommands, argv: Sequence[str] | None) -> int:
    """``roboassist <verb> <subcommand> [flags]``: usage on request (exit 0) or when the subcommand is
    missing (stderr, exit 2); an unknown one is a :class:`UsageError`."""
    args = list(argv or [])
    if args and args[0] in ("-h", "--help", "help"):
        print(usage(verb, subcommands))
        return 0
    if not args or args[0].startswith("-"):
        print(usage(verb, subcommands), file=sys.stderr)
        return 2
    name, rest = args[0], args[1:]
    if name not in subcommands:
        raise UsageError(f"unknown subcommand {name!r}; expected one of: {', '.join(subcommands)}")
    config, run = subcommands[name]
    return run(parse_config(config, rest, prog=f"roboassist {verb} {name}"))


def main(argv: Sequence[str] | None = None) -> int:
    return run_subcommand("dataset", SUBCOMMANDS, argv)
