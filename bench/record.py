"""Recording benchmark: scripted demonstrations per skill through `roboassist record`'s own loop.

Run: ``.venv/bin/python bench/record.py [--episodes 3] [--skills grasp,place,handover] [--width 96]
[--grasp-objects bottle,gauze,aluminum_box]`` (one process, CPU only; skills whose expert does not exist
yet are reported as such). Grasp is measured per object class (each class has its own dataset and
expert: the edge grasp and the two-hand box grasp run longer episodes than the bottle's wrap).

Per skill, into a fresh temporary dataset (failures kept, so sizes and rates count every episode):
attempted episodes per hour of wall clock, the expert's success in them, the recording real-time
factor (simulated seconds / wall seconds), disk size per episode, and where the wall time goes:
``simulate`` (physics, expert IK, rendering the cameras) vs ``write`` (LeRobot: PNG frames, AV1
encoding, Parquet, the per-episode finalize + reopen that makes each episode durable). The process's
first save also pays torch's import inside LeRobot (several seconds); a warm-up episode absorbs it.
"""

from __future__ import annotations

import argparse
import os
import platform
import tempfile
from pathlib import Path

from roboassist_vla.data.collection import SKILLS, RecordConfig, expert_class, record
from roboassist_vla.data.exceptions import DataError
from roboassist_vla.data.summary import disk_bytes


def bench_skill(skill: str, obj: str | None, episodes: int, width: int, height: int, root: Path) -> str:
    common = dict(skill=skill, object=obj, width=width, height=height, keep_failures=True, progress=False)
    record(RecordConfig(**common, episodes=1, seed=10_000, max_steps=5, root=root / "warmup"))
    s = record(RecordConfig(**common, episodes=episodes, seed=0, root=root / "bench"))
    per_hour = 3600.0 * s.attempted / s.wall_seconds
    rtf = s.sim_seconds / s.wall_seconds
    kb = disk_bytes(s.root) / 1e3 / max(s.saved, 1)
    simulate, write = (100.0 * t / s.wall_seconds for t in (s.simulate_seconds, s.write_seconds))
    name = f"{skill} {obj}" if obj else skill
    return (
        f"{name:22s} {s.successes}/{s.attempted} succeeded  {per_hour:6.0f} episodes/h  RTF {rtf:4.2f}  "
        f"{s.frames / max(s.saved, 1):5.0f} frames/ep  {kb:7.1f} KB/ep  "
        f"simulate {simulate:3.0f}%  write {write:3.0f}%  ({s.wall_seconds:.1f} s wall)"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=3)
    parser.add_argument("--skills", default=",".join(SKILLS))
    parser.add_argument("--width", type=int, default=96)
    parser.add_argument("--height", type=int, default=96)
    parser.add_argument("--grasp-objects", default="bottle", help="comma-separated grasp target classes")
    args = parser.parse_args()
    print(
        f"scripted recording, {args.episodes} full-length episodes per skill, cameras global+head+wrist at "
        f"{args.width}x{args.height}, 30 fps; {platform.processor() or platform.machine()}, "
        f"{os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.1f}"
    )
    with tempfile.TemporaryDirectory() as tmp:
        for skill in (s.strip() for s in args.skills.split(",") if s.strip()):
            try:
                expert_class(skill)
            except DataError as err:
                print(f"{skill:9s} skipped: {err}")
                continue
            grasped = [o.strip() for o in args.grasp_objects.split(",") if o.strip()]
            for obj in grasped if skill == "grasp" else [None]:
                where = Path(tmp) / f"{skill}_{obj}"
                print(bench_skill(skill, obj, args.episodes, args.width, args.height, where), flush=True)


if __name__ == "__main__":
    main()
