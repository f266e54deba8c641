"""Carry benchmark: does a grasped object survive transport on the walking G1?

Run: ``.venv/bin/python bench/carry.py [--classes='[bottle,gauze]'] [--seeds=3] [--to=operating_table]
[--noslip_iterations=10]``
(CPU only, no rendering; ~10 s of wall time per episode).

Per class and seed, in the deployment's world (``runtime.deployment.Deployment``: the instrument row,
L3 on every tick, L1 on every base command, the walking base unless ``--base=kinematic``): the
``grasp_<class>`` skill at its sterile-table station, then ``navigate(--to)`` with the executor's
hold, as the deployment runs them. Counted: grasps verified, objects still held on arrival (hand
contacts only, lifted: the privileged perception's ``holding``), the simulated time at which a
carried object was lost, L3 latches and falls; success with the 95% Wilson interval.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import draccus
import numpy as np

import roboassist_vla.sim  # noqa: F401  (MUJOCO_GL before mujoco is imported)
from roboassist_vla.envs.workflow import WorkflowBase
from roboassist_vla.eval.statistics import wilson_interval
from roboassist_vla.planner.workflow_knowledge import default_workflow
from roboassist_vla.runtime.deployment import Deployment
from roboassist_vla.runtime.deployment_config import DeploymentConfig
from roboassist_vla.runtime.privileged_perception import PrivilegedPerception
from roboassist_vla.runtime.skill import Skill, SkillStatus
from roboassist_vla.runtime.skills.context import SkillContext, ready_action
from roboassist_vla.runtime.skills.library import build_skill
from roboassist_vla.runtime.work_stations import row_positions

ONE_HAND = ("bottle", "blue_capped_cup", "syringe", "surgical_instrument", "gauze")


@dataclass
class CarryBenchConfig:
    classes: tuple[str, ...] = ONE_HAND
    seeds: int = 3
    first_seed: int = 0
    # Where the object is carried: operating_table (the handover staging pose) or handover_table.
    to: str = "operating_table"
    base: WorkflowBase = "walking"
    skills_source: str = "scripted"
    # The instrument row: the carried class alone (empty) or these classes (each must be a need of the
    # procedure: e.g. [surgical_instrument, gauze], the demo's row).
    row: tuple[str, ...] = ()
    # MuJoCo's noslip pass in the deployment world (`DeploymentConfig.noslip_iterations`; 10: the
    # instrument stays in its lateral pinch).
    noslip_iterations: int = 0


@dataclass
class CarryResult:
    obj: str
    seed: int
    grasped: bool
    held: bool
    lost_at: float | None
    detail: str
    latches: int
    fell: bool
    sim_s: float
    grasp_s: float  # simulated seconds the grasp skill took
    navigate_s: float  # ... and the navigation (0 when the grasp failed)


def procedure_with(obj: str) -> str:
    """The first procedure of procedures.yaml with a need for ``obj``."""
    workflow = default_workflow()
    return next(p.procedure_id for p in workflow.procedures if any(n.obj == obj for n in p.needs))


def _run_skill(dep: Deployment, skill: Skill, params: dict, state: dict, on_step: Callable[[], None]) -> str:
    """Tick ``skill`` to its end with the executor's hold semantics; returns the outcome line."""
    env = dep.env
    obs, info = state["obs"], state["info"]
    skill.start(params, obs, info)
    while True:
        if dep.safety.latched:
            return "failed: L3 latched " + dep.safety.sample.reason
        tick = skill.tick(obs, info)
        if tick.status is not SkillStatus.RUNNING:
            state["obs"], state["info"] = obs, info
            return f"{tick.status.value}: {tick.detail}"
        assert tick.action is not None
        state["hold"] = np.array(tick.action, copy=True)
        state["hold"][-3:] = 0.0
        obs, _, _, _, info = env.step(dep.safety.filter(tick.action))
        on_step()
        if info.get("fell"):
            state["obs"], state["info"] = obs, info
            return "failed: fell"


def carry_episode(cfg: CarryBenchConfig, obj: str, seed: int) -> CarryResult:
    row = cfg.row or (obj,)
    dcfg = DeploymentConfig(procedure=procedure_with(obj), objects=row, seed=seed, base=cfg.base,
                            noslip_iterations=cfg.noslip_iterations)  # fmt: skip
    dcfg.rerun.enabled = False
    dcfg.skills.source = cfg.skills_source
    dep = Deployment(dcfg)
    env = dep.env
    obs, info = env.reset(seed=seed)
    perception = PrivilegedPerception(env, dep._standby())
    ctx = SkillContext(env, cfg.skills_source, row_positions(dep.objects), dep._standby(), seed)
    state: dict = {"obs": obs, "info": info, "hold": ready_action(env)}
    lost: list[float] = []
    carrying = [False]

    def on_step() -> None:
        if carrying[0] and not lost and perception.held_by(obj) is None:
            lost.append(env.time)

    hold = lambda: state["hold"]  # noqa: E731
    grasp = _run_skill(dep, build_skill(f"grasp_{obj}", ctx, hold), {"hand": "right"}, state, on_step)
    grasp_s = env.time
    grasped = grasp.startswith("succeeded") and perception.held_by(obj) is not None
    detail = grasp
    if grasped:
        carrying[0] = True
        nav = _run_skill(dep, build_skill("navigate", ctx, hold), {"target": cfg.to}, state, on_step)
        detail = nav
    held = grasped and not env.fell and perception.held_by(obj) is not None
    return CarryResult(obj, seed, grasped, held, lost[0] if lost else None, detail, len(dep.safety.latches),
                       env.fell, env.time, grasp_s, env.time - grasp_s if grasped else 0.0)  # fmt: skip


def main(argv: list[str] | None = None) -> None:
    cfg = draccus.parse(CarryBenchConfig, args=argv)
    wall = time.perf_counter()
    rows: list[CarryResult] = []
    for obj in cfg.classes:
        for seed in range(cfg.first_seed, cfg.first_seed + cfg.seeds):
            r = carry_episode(cfg, obj, seed)
            rows.append(r)
            lost = f"lost at {r.lost_at:.1f} s" if r.lost_at is not None else ""
            line = f"{obj:20s} seed {seed:2d} grasped {r.grasped!s:5s} held {r.held!s:5s} {lost:16s} "
            times = f"grasp {r.grasp_s:4.1f} s navigate {r.navigate_s:4.1f} s"
            print(line + f"latches {r.latches} fell {r.fell} {times} | {r.detail}", flush=True)
    print(f"\ncarry to {cfg.to}, base {cfg.base} ({time.perf_counter() - wall:.0f} s wall)")
    for obj in cfg.classes:
        mine = [r for r in rows if r.obj == obj]
        g = sum(r.grasped for r in mine)
        h = sum(r.held for r in mine)
        times = [r.grasp_s for r in mine if r.grasped], [r.navigate_s for r in mine if r.held]
        mean = [f"{np.mean(t):.1f}" if t else "-" for t in times]
        print(f"{obj:20s} grasped {g}/{len(mine)}  held after transport {h}/{g} of grasped, "
              f"{h}/{len(mine)} overall {wilson_interval(h, len(mine))}; mean s: grasp {mean[0]}, "
              f"navigate {mean[1]}")  # fmt: skip
    total = sum(r.held for r in rows)
    print(f"{'all':20s} held {total}/{len(rows)} {wilson_interval(total, len(rows))}")


if __name__ == "__main__":
    main()
