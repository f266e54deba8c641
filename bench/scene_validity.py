"""Scene-validity benchmark: how many seeded scenes leave the grasp target graspable, before and after
the sampler rejects invalid ones (:mod:`roboassist_vla.sim.scene.scene_validity`).

Run: ``.venv/bin/python bench/scene_validity.py [--scenes=1000] [--first_seed=0]
[--classes='[bottle,gauze]'] [--rows='[surgical_instrument+gauze]'] [--min_gap=0.032]``
(sampling only: no physics step, no rendering; ~2 min for the defaults on one core).

Per ``grasp_<class>`` task (``GraspEnv`` with its distractors, the seeds ``bench/experts.py`` runs:
``reset(seed=s)``, s = first_seed, first_seed + 1, ...) and per deployment instrument row (the
``WorkflowEnv`` of ``runtime.deployment``: the row's objects, each a grasp target): the scenes the
old sampler (``reject_invalid=False``) draws that are valid, the scenes with each kind of problem
(``no_spot``: the old sampler found no free spot for an object and raised) and the object pairs most
often too close; then with rejection, the scenes that are valid (all, or an
``InvalidSceneError``), the seeds whose scene changed (invalid ones only: a valid seed's scene is
checked to be bit-identical) and the placement draws a scene took (mean, max).
"""

from __future__ import annotations

import time
from collections import Counter
from dataclasses import dataclass, replace

import draccus

import roboassist_vla.sim  # noqa: F401  (MUJOCO_GL before mujoco is imported)
from roboassist_vla.envs.base import RoboAssistEnv
from roboassist_vla.envs.tasks import GraspEnv
from roboassist_vla.envs.workflow import WorkflowEnv
from roboassist_vla.runtime.work_stations import instrument_row
from roboassist_vla.sim.exceptions import InvalidSceneError, PlacementError
from roboassist_vla.sim.scene import OBJECT_CLASS_NAMES, OperatingRoomConfig
from roboassist_vla.sim.scene.scene_validity import MIN_TARGET_GAP_M, PROBLEM_KINDS


@dataclass
class SceneValidityBenchConfig:
    scenes: int = 1000
    first_seed: int = 0
    classes: tuple[str, ...] = OBJECT_CLASS_NAMES
    # Deployment instrument rows, each the '+'-joined objects of one procedure's needs (the object
    # sets of eval/inventory_benchmark.py).
    rows: tuple[str, ...] = (
        "surgical_instrument+gauze", "blue_capped_cup", "bottle+syringe+gauze", "surgical_drape+aluminum_box",
    )  # fmt: skip
    min_gap: float = MIN_TARGET_GAP_M  # m, a target's gap to every other footprint


def _env(case: str, scene: OperatingRoomConfig) -> RoboAssistEnv:
    if case.startswith("grasp_"):
        return GraspEnv(case.removeprefix("grasp_"), obs_type="state", scene=scene)
    objects = tuple(case.removeprefix("row_").split("+"))
    sterile = OperatingRoomConfig().tables.sterile_table
    return WorkflowEnv(base="kinematic", obs_type="state", on_table=objects,
                       spawn=instrument_row(sterile, objects), scene=scene)  # fmt: skip


def bench_case(case: str, cfg: SceneValidityBenchConfig) -> str:
    rand = OperatingRoomConfig().randomization
    old_env = _env(case, OperatingRoomConfig(randomization=replace(rand, reject_invalid=False)))
    new_env = _env(case, OperatingRoomConfig(randomization=replace(rand, min_target_gap=cfg.min_gap)))
    kinds: Counter[str] = Counter()
    close: Counter[str] = Counter()
    valid_before = valid_after = changed = errors = same_valid = 0
    draws: list[int] = []
    for seed in range(cfg.first_seed, cfg.first_seed + cfg.scenes):
        try:
            old = old_env.sample_scene(seed)
        except PlacementError:  # the old sampler gave up on this seed
            old = None
            kinds["no_spot"] += 1
        else:
            check = old_env.check_scene(old, cfg.min_gap)
            valid_before += check.valid
            kinds.update({p.kind for p in check.problems})
            close.update({f"{p.obj}~{p.other}" for p in check.problems if p.kind == "too_close"})
        try:
            new = new_env.sample_scene(seed)
        except InvalidSceneError:
            errors += 1
            continue
        valid_after += new_env.check_scene(new, cfg.min_gap).valid
        draws.append(new.placement_draws)
        if old is not None:
            changed += new.objects != old.objects
            same_valid += check.valid and new == replace(old, placement_draws=1)
    reasons = ", ".join(f"{k} {kinds[k]}" for k in ("no_spot", *PROBLEM_KINDS) if kinds[k]) or "-"
    top = ", ".join(f"{pair} {n}" for pair, n in close.most_common(3)) or "-"
    return (f"{case:40s} before {valid_before:4d}/{cfg.scenes}  after {valid_after:4d}/{cfg.scenes} "
            f"(errors {errors}, changed {changed}, valid kept identical {same_valid}/{valid_before}, "
            f"draws mean {sum(draws) / max(len(draws), 1):.2f} max {max(draws, default=0)})\n"
            f"{'':40s} reasons (scenes): {reasons}; too close most often: {top}")  # fmt: skip


def main(argv: list[str] | None = None) -> None:
    cfg = draccus.parse(SceneValidityBenchConfig, args=argv)
    print(f"scene validity, seeds {cfg.first_seed}..{cfg.first_seed + cfg.scenes - 1}, "
          f"min gap {cfg.min_gap * 1000:.0f} mm (sampling only, no physics)")  # fmt: skip
    start = time.perf_counter()
    for case in [f"grasp_{c}" for c in cfg.classes] + [f"row_{r}" for r in cfg.rows]:
        print(bench_case(case, cfg), flush=True)
    print(f"done in {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
