"""One JSONL row per episode, resumable, filled by worker processes: what every suite runs through.

A suite lists its jobs as ``(method, seed)`` pairs and gives a picklable ``run(method, seed) -> row``.
:func:`run_rows` keeps ``<folder>/episodes.jsonl`` (one row per finished episode, flushed as it
arrives, so an interrupted run loses at most the episodes in flight) and ``<folder>/config.json``
(the suite's settings except the episode count). A rerun with the same settings skips the pairs the
file already holds; rows from other settings are refused rather than mixed into one report.
"""

from __future__ import annotations

import gc
import json
import multiprocessing
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any

from tqdm import tqdm

from roboassist_vla.eval.errors import EvalConfigError

Row = dict[str, Any]
Job = tuple[str, int]
ROWS_FILE, CONFIG_FILE = "episodes.jsonl", "config.json"


def read_rows(path: Path) -> list[Row]:
    """The rows of ``path``; a last line cut off by an interrupted write is dropped from the file."""
    if not path.exists():
        return []
    text = path.read_text()
    if text and not text.endswith("\n"):
        text = text[: text.rfind("\n") + 1]
        path.write_text(text)
    return [json.loads(line) for line in text.splitlines() if line.strip()]


def _check_settings(folder: Path, settings: dict[str, Any]) -> None:
    path = folder / CONFIG_FILE
    wanted = json.loads(json.dumps(settings, default=str))
    if path.exists() and (folder / ROWS_FILE).exists():
        held = json.loads(path.read_text())
        if held != wanted:
            changed = sorted(k for k in set(held) | set(wanted) if held.get(k) != wanted.get(k))
            raise EvalConfigError(
                "output_dir",
                str(folder.parent),
                f"a folder without {folder.name}/ rows of other settings (they differ in {changed}); "
                "pick another --output_dir or delete that folder",
            )
    path.write_text(json.dumps(wanted, indent=1, sort_keys=True) + "\n")


def run_rows(
    folder: Path,
    settings: dict[str, Any],
    jobs: Sequence[Job],
    run: Callable[[str, int], Row],
    workers: int = 1,
    progress: bool = True,
    desc: str = "eval",
) -> list[Row]:
    """Every job's row, in ``jobs`` order: the ones ``folder/episodes.jsonl`` holds, the rest run now.

    ``workers`` > 1 runs the missing jobs in that many spawned processes (spawned, not forked: a
    forked MuJoCo/GL or torch state is not safe to reuse); each row gets ``method`` and ``seed``.
    """
    if workers < 1:
        raise EvalConfigError("workers", workers, ">= 1")
    folder.mkdir(parents=True, exist_ok=True)
    _check_settings(folder, settings)
    rows_path = folder / ROWS_FILE
    held = {(r["method"], r["seed"]): r for r in read_rows(rows_path)}
    todo = [j for j in dict.fromkeys(jobs) if j not in held]
    with rows_path.open("a") as f, tqdm(total=len(todo), desc=desc, disable=not progress) as bar:

        def keep(job: Job, row: Row) -> None:
            row = {"method": job[0], "seed": job[1], **row}
            f.write(json.dumps(row) + "\n")
            f.flush()
            held[job] = row
            bar.update(1)

        if workers == 1 or len(todo) <= 1:
            # The CLI's imports (torch, lerobot) leave a large heap; frozen, it is not walked again by
            # the full collection each symbolic episode runs first (0.5 s there instead of ~1 ms).
            gc.freeze()
            try:
                for job in todo:
                    keep(job, run(*job))
            finally:
                gc.unfreeze()
        else:
            context = multiprocessing.get_context("spawn")
            with ProcessPoolExecutor(min(workers, len(todo)), mp_context=context) as pool:
                futures = {pool.submit(run, *job): job for job in todo}
                try:
                    for fut in as_completed(futures):
                        keep(futures[fut], fut.result())
                except BaseException:
                    for fut in futures:
                        fut.cancel()
                    raise
    return [held[j] for j in dict.fromkeys(jobs)]
