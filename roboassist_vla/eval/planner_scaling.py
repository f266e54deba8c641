"""Scaling study: what one request update costs as the queue grows and as k* moves through it.

Each sample is one update cycle on a synthetic procedure of n deliveries (about 4 tasks each, so
queues of 10, 20, 40 and 80 tasks for n = 3, 5, 10, 20), with the whole procedure planned ahead.
Objects are instances of the paper's classes (``gauze_3`` is the fourth gauze); the seed draws
their classes, each delivery's mode (at most three placed on the handover-table slots) and its
gate (the stage's completion node or none). The robot is executing the first task when the
surgeon swaps two adjacent deliveries at the *head* (the second and third delivery: the first is
being served), the *middle*, or the *tail* (the last two) of the queue. RoboAssist and FullReplan
then run that cycle on the identical state and observations; reported per cell are the planning
tokens (input + output, cached or not), the latency model's time and the tasks re-planned, and
the RoboAssist / FullReplan ratios paired by seed with 95 % bootstrap intervals.
"""

from __future__ import annotations

import random
from dataclasses import dataclass, replace

from roboassist_vla.eval.statistics import Ratio, Summary, paired_ratio, summarize
from roboassist_vla.planner.agent_state import AgentConfig, ReplanPolicy
from roboassist_vla.planner.agent_step import RoboAssistAgent
from roboassist_vla.planner.backends.deterministic import DeterministicBackend
from roboassist_vla.planner.history import PlanningCall
from roboassist_vla.planner.human_track import Channel
from roboassist_vla.planner.latency_model import LLMLatencyModel
from roboassist_vla.planner.memory import OrderUpdate
from roboassist_vla.planner.observations import Observations
from roboassist_vla.planner.skills import default_skill_library
from roboassist_vla.planner.vocabulary import HANDOVER_SLOTS, HANDS, OBJECTS, STANDBY, STERILE_TABLE
from roboassist_vla.planner.workflow_knowledge import DeliveryMode, NeedSpec, NodeSpec, Procedure, StageSpec
from roboassist_vla.planner.world_state import WorldState, hand_empty, object_at, robot_at, site_free

QUEUE_LENGTHS = (10, 20, 40, 80)
POSITIONS = ("head", "middle", "tail")
TASKS_PER_DELIVERY = 4
NEEDS_PER_STAGE = 4


def needs_for(queue_length: int) -> int:
    """Deliveries that make a queue of about ``queue_length`` tasks (at least three)."""
    return max(3, round(queue_length / TASKS_PER_DELIVERY))


def scaling_procedure(n: int, rng: random.Random) -> Procedure:
    """A procedure of ``n`` deliveries of object instances, four per stage."""
    objects = [f"{rng.choice(OBJECTS)}_{i}" for i in range(n)]
    places = set(rng.sample(range(n), min(len(HANDOVER_SLOTS), n // 4)))
    stages = []
    for k in range(0, n, NEEDS_PER_STAGE):
        stage, node_id = f"s{k // NEEDS_PER_STAGE}", f"event_{k // NEEDS_PER_STAGE}"
        node = NodeSpec(node_id, stage, f"{stage} finished", (), frozenset(Channel), (f"{stage} is done",),
                        (f"{stage} is not done",), node_id)  # fmt: skip
        needs = tuple(
            _need(stage, k // NEEDS_PER_STAGE, objects[i], i in places, node_id, rng)
            for i in range(k, min(n, k + NEEDS_PER_STAGE))
        )
        stages.append(StageSpec(stage, stage, (10.0, 20.0), node, needs))
    return Procedure(f"scaling_{n}", f"{n} deliveries", tuple(stages))


def _need(stage: str, index: int, obj: str, place: bool, node_id: str, rng: random.Random) -> NeedSpec:
    mode = DeliveryMode.PLACE if place else DeliveryMode.HANDOVER
    return NeedSpec(f"{stage}.{obj}", stage, index, obj, mode, (node_id,) if rng.random() < 0.5 else ())


def _need(stage: str, index: int, obj: str, place: bool, node_id: str, rng: random.Random) -> NeedSpec:
    mode = DeliveryMode.PLACE if place else DeliveryMode.HANDOVER
    return NeedSpec(f"{stage}.{obj}", stage, index, obj, mode, (node_id,) if rng.random() < 0.5 else ())


def swap_at(n: int, position: str, rng: random.Random) -> tuple[int, int]:
    """Indices of the two adjacent deliveries an update swaps at ``position``."""
    if position == "head":
        return 1, 2
    if position == "tail":
        return n - 2, n - 1
    mid = max(1, min(n - 3, n // 2 - 1 + rng.choice((-1, 0, 1))))
    return mid, mid + 1


@dataclass(frozen=True)
class CycleCost:
    queue: int
    residual: tuple[PlanningCall, ...]
    full: tuple[PlanningCall, ...]


def update_cycle(n: int, position: str, seed: int, config: AgentConfig) -> CycleCost:
    """RoboAssist and FullReplan on the same update cycle of a seeded synthetic procedure."""
    rng = random.Random(f"scaling-{n}-{position}-{seed}")
    procedure = scaling_procedure(n, rng)
    objects = [need.obj for need in procedure.needs]
    skills = default_skill_library(objects)
    atoms = {robot_at(STANDBY), *(hand_empty(h) for h in HANDS), *(site_free(s) for s in HANDOVER_SLOTS)}
    world = WorldState(frozenset(atoms | {object_at(o, STERILE_TABLE) for o in objects}))
    backend = DeterministicBackend()
    residual = RoboAssistAgent(procedure, backend, replace(config, replanning=ReplanPolicy.RESIDUAL), skills)
    full = RoboAssistAgent(procedure, backend, replace(config, replanning=ReplanPolicy.FULL), skills)
    state = residual.step(residual.initial_state(world), Observations(0.0, world=world)).state
    a, b = swap_at(n, position, rng)
    update = OrderUpdate((objects[b], objects[a]), 1.0)
    obs = Observations(1.0, updates=(update,), world=state.world, executor_idle=False)
    return CycleCost(len(state.tasks), residual.step(state, obs).planning, full.step(state, obs).planning)


@dataclass(frozen=True)
class ScalingCell:
    queue_length: int
    position: str
    samples: int
    queue_tasks: Summary
    #: method ("residual", "full") → metric → summary over the samples.
    cost: dict[str, dict[str, Summary]]
    #: metric → RoboAssist / FullReplan paired ratio.
    ratios: dict[str, Ratio]


def scaling_study(seeds: list[int], latency: LLMLatencyModel, config: AgentConfig) -> list[ScalingCell]:
    """Every (queue length, k* position) cell over ``seeds``."""
    metrics = {
        "tokens": lambda cs: float(sum(c.tokens for c in cs)),
        "latency_s": lambda cs: sum(latency.call_time(c) for c in cs),
        "re-planned tasks": lambda cs: float(sum(c.regenerated for c in cs)),
    }
    cells = []
    for length in QUEUE_LENGTHS:
        n = needs_for(length)
        for position in POSITIONS:
            costs = [update_cycle(n, position, seed, config) for seed in seeds]
            values = {
                method: {m: [f(getattr(c, method)) for c in costs] for m, f in metrics.items()}
                for method in ("residual", "full")
            }
            cells.append(
                ScalingCell(
                    length,
                    position,
                    len(costs),
                    summarize([float(c.queue) for c in costs]),
                    {meth: {m: summarize(v) for m, v in vs.items()} for meth, vs in values.items()},
                    {m: paired_ratio(values["residual"][m], values["full"][m]) for m in metrics},
                )
            )
    return cells
