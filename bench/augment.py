"""Augmentation benchmark: N scripted source demos per skill -> M MimicGen-style generated ones, through
`roboassist record`'s own loop (``--source=augmented``).

Run: ``.venv/bin/python bench/augment.py [--skills grasp:bottle,grasp:blue_capped_cup,place,handover]
[--sources 3] [--per-source 5] [--cameras head] [--width 64] [--height 64] [--workers 2]`` (CPU only;
one skill per worker process). A skill is ``grasp:<object>`` for a grasp class.

Per skill, into fresh temporary datasets: the sources (scripted, seeds 0..N-1, successes only), then
``N x per_source`` generated attempts (seeds 1000..) re-targeted from them. Reported: the generation
success rate (the env's own predicate, 95% Wilson interval), the multiplier (generated episodes saved
per source episode used), generated episodes per hour of wall clock (source replay + generation +
rendering + writing, everything ``roboassist record --source=augmented`` does) and the share of it
spent simulating vs writing, next to the scripted recording's own episodes per hour.
"""

from __future__ import annotations

import argparse
import os
import platform
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from roboassist_vla.data.augmentation import AugmentConfig
from roboassist_vla.data.collection import RecordConfig, dataset_root, record
from roboassist_vla.eval.statistics import wilson_interval

AUGMENTED_SEED = 1000


def bench_skill(args: tuple[str, int, int, list[str], int, int]) -> str:
    spec, sources, per_source, cameras, width, height = args
    skill, _, obj = spec.partition(":")
    common = dict(skill=skill, object=obj or None, cameras=cameras, width=width, height=height)
    common["progress"] = False
    with tempfile.TemporaryDirectory(prefix="bench_augment_") as tmp:
        root = Path(tmp)
        src_cfg = RecordConfig(**common, episodes=sources, seed=0, root=root / "source")
        src = record(src_cfg)
        if src.saved == 0:
            return f"{spec:14s} no successful source episode ({src.line()})"
        start = time.perf_counter()
        augment = AugmentConfig(source_root=dataset_root(src_cfg), per_source=per_source)
        gen = record(RecordConfig(**common, source="augmented", seed=AUGMENTED_SEED, root=root / "augmented",
                                  augment=augment))  # fmt: skip
        wall = time.perf_counter() - start
    ok, n = gen.successes, gen.attempted
    simulate, write = (100.0 * t / wall for t in (gen.simulate_seconds, gen.write_seconds))
    scripted_rate = 3600 * src.attempted / src.wall_seconds
    return (
        f"{spec:14s} sources {src.saved}/{src.attempted} (scripted {scripted_rate:4.0f} ep/h)  "
        f"generated {ok:3d}/{n:<3d} = {100 * ok / max(n, 1):5.1f}% {wilson_interval(ok, n)!s:24s} "
        f"multiplier {src.saved} -> {gen.saved} (x{gen.saved / src.saved:.1f})  "
        f"{3600 * n / wall:5.0f} generated ep/h  simulate {simulate:3.0f}%  write {write:3.0f}%  "
        f"({wall:.0f} s wall, {gen.frames / max(gen.saved, 1):.0f} frames/ep)"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--skills", default="grasp:bottle,grasp:blue_capped_cup,place,handover")
    parser.add_argument("--sources", type=int, default=3)
    parser.add_argument("--per-source", type=int, default=5)
    parser.add_argument("--cameras", default="head")
    parser.add_argument("--width", type=int, default=64)
    parser.add_argument("--height", type=int, default=64)
    parser.add_argument("--workers", type=int, default=min(2, os.cpu_count() or 1))
    args = parser.parse_args()
    skills = [s.strip() for s in args.skills.split(",") if s.strip()]
    cameras = [c.strip() for c in args.cameras.split(",") if c.strip()]
    jobs = [(s, args.sources, args.per_source, cameras, args.width, args.height) for s in skills]
    print(f"# augmentation benchmark on {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, "
          f"{args.workers} workers; cameras {cameras} at {args.width}x{args.height}")  # fmt: skip
    with ProcessPoolExecutor(max_workers=max(1, min(args.workers, len(jobs)))) as pool:
        for line in pool.map(bench_skill, jobs):
            print(line, flush=True)


if __name__ == "__main__":
    main()
