"""The serialized planning context C_t sent to a planner (and counted for deterministic runs).

The same builder serves every method, so token differences come only from what each method asks
to regenerate (residual: the affected window after k*; FullReplan: every pending task; Reactive:
the remaining plan over its flat context), never from different wording. Every part the prompt
carries is read for the requested requirements only, so a call that regenerates little is small.

What the context holds, and why (the paper's C_t = ⟨s_t, Z_t, K, M_t, H_t⟩ as each method needs it):

* ``state`` — the state the new tasks start from: the revalidated s_t progressed through the
  expected effects e_j of the retained unfinished tasks. That *is* the prefix's contribution the
  suffix must be compatible with (its committed effects), so the retained tasks are referenced,
  not re-described: ``retained`` gives their ids (as ranges) and the requirements they deliver,
  in order. Of that state only the facts a planner reads for the requested requirements are sent
  (:func:`planning_state_json`: base location, both hands, where each requested object rests, the
  free handover slots) — one rule for every method, so residual replanning sends the sites of the
  suffix's objects and FullReplan those of every unfinished requirement, which it must re-plan.
  :func:`planning_state_from_json` rebuilds a state from them; the tests check that the
  deterministic planner produces the same plan from it, i.e. that nothing it reads is left out.
* ``requirements`` — the open requirements the method regenerates tasks for (residual: those the
  retained prefix does not deliver; FullReplan: every open one), and ``human_process`` only the
  nodes that gate them (the Reactive agent sends its flat ``status`` instead).
* ``skills`` — the part of K the requested requirements can use (:func:`prompt_skills`: their
  objects' grasps and the shared skills with ``object`` over those objects and any held one;
  ``retreat`` and ``wait`` serve no delivery and are left out).
* ``rejoin`` — residual replanning only: the pending tasks kept after the regenerated window, by
  id, and the facts about hands and slots they need from the window's end state.
* ``history`` — at most ``history_window`` records of H_t, of those a planner of the requested
  requirements reads (instruction updates, their tasks' invocations and outcomes): one rule for
  every method.
* the system message — the instructions: static, identical for every call and method, hence a
  cacheable prefix (see :mod:`~roboassist_vla.planner.backends.tokens`).
"""

from __future__ import annotations

import json
import re
from collections.abc import Iterable
from functools import cache

from roboassist_vla.planner.affected_window import entry_facts
from roboassist_vla.planner.backends.base import PlannedTask, PlanRequest
from roboassist_vla.planner.memory import Requirement
from roboassist_vla.planner.robot_task import RobotTask, TaskRole
from roboassist_vla.planner.skills import SkillLibrary
from roboassist_vla.planner.vocabulary import HANDOVER_SLOTS, HANDS
from roboassist_vla.planner.world_state import (
    Atom,
    WorldState,
    hand_empty,
    holding,
    object_at,
    robot_at,
    site_free,
)


def compact_json(obj: object) -> str:
    """JSON as it is sent to the planner (no whitespace, UTF-8 kept)."""
    return json.dumps(obj, separators=(",", ":"), ensure_ascii=False)


_dumps = compact_json


@cache
def system_prompt() -> str:
    """The static instructions: identical for every call and method (a cacheable prefix)."""
    return (
        "You plan robot tasks for a humanoid surgical assistant. Deliver the `requirements` in order, "
        "starting from `state` (after the `retained` tasks, which run first: do not repeat them). Tasks "
        "named in `rejoin` run after yours unchanged: leave its `needs` true. Use the listed `skills`; each "
        "task's precondition must hold when reached. One handover or place per requirement has role "
        "'deliver'; other tasks 'prepare' or 'stow'. Gates handle human readiness. If an object is nowhere, "
        "stop before its requirement and name it in 'blocked'. Reply with JSON only: "
        '{"tasks":[{"skill":...,"params":{...},"requirement":<id>,"role":...}],"blocked":null}.'
    )


#: Skills no delivery needs (the planner never generates them); left out of every prompt.
_UNUSED_IN_DELIVERY = frozenset({"retreat", "wait"})


def prompt_skills(request: PlanRequest) -> SkillLibrary:
    """The skills the requested requirements can use: K narrowed to their objects and the held ones."""
    held = (request.start_state.held_by(h) for h in HANDS)
    narrowed = request.skills.restricted([r.obj for r in request.requirements] + [o for o in held if o])
    return SkillLibrary(tuple(s for s in narrowed.skills if s.name not in _UNUSED_IN_DELIVERY))


#: Predicates of the kept tail's entry facts a window can change (its hands and the handover slots).
_REJOIN_PREDICATES = frozenset({"hand_empty", "holding", "site_free"})


def rejoin_json(request: PlanRequest) -> dict[str, object] | None:
    """The kept tail by reference, with the facts it needs from the window's end state."""
    if not request.kept_after:
        return None
    needs = entry_facts(request.kept_after, _REJOIN_PREDICATES)
    return {
        "tasks": id_ranges(t.task_id for t in request.kept_after),
        "needs": [f"{a[0]}({','.join(a[1:])})" for a in needs],
    }


def task_signature(skill: str, params: dict[str, object]) -> str:
    """``grasp_gauze(right,sterile_table)``: a skill invocation for the history lines, in few tokens."""
    return f"{skill}({','.join(str(v) for v in params.values())})"


_TASK_ID = re.compile(r"t(\d+)")


def id_ranges(task_ids: Iterable[str]) -> str:
    """``t3,t4,t5,t9`` → ``"t3-t5,t9"``: consecutive generated ids as ranges, others as they are."""
    parts: list[str] = []
    run: list[int] = []

    def flush() -> None:
        if run:
            parts.append(f"t{run[0]}" if len(run) == 1 else f"t{run[0]}-t{run[-1]}")
            run.clear()

    for task_id in task_ids:
        m = _TASK_ID.fullmatch(task_id)
        if m is None:
            flush()
            parts.append(task_id)
            continue
        n = int(m.group(1))
        if run and n != run[-1] + 1:
            flush()
        run.append(n)
    flush()
    return ",".join(parts)


def retained_json(retained: Iterable[RobotTask]) -> dict[str, object] | None:
    """The retained prefix by reference: task ids and the requirements it delivers, in order."""
    tasks = tuple(retained)
    if not tasks:
        return None
    delivers = [t.requirement_id for t in tasks if t.role is TaskRole.DELIVER and t.requirement_id]
    return {"tasks": id_ranges(t.task_id for t in tasks), "delivers": delivers}


def planning_state_json(state: WorldState, requirements: Iterable[Requirement]) -> dict[str, object]:
    """The facts of ``state`` a planner reads to serve ``requirements`` (nothing else).

    Serving a requirement reads where the robot is, what each hand holds (to grasp with a free hand
    or stow a held object), where the requirement's object rests, and which handover slots are free
    (for ``place`` deliveries). Objects that are neither requested nor held, and delivered ones,
    are not read: they are left out.
    """
    objects = {r.obj: site for r in requirements if (site := state.site_of(r.obj)) is not None}
    return {
        "robot_at": state.robot_location,
        "hands": {h: state.held_by(h) for h in HANDS},
        "objects": objects,
        "free_slots": list(state.free_slots()),
    }


def planning_state_from_json(data: dict[str, object]) -> WorldState:
    """The state an LLM can reconstruct from :func:`planning_state_json` (unlisted facts false)."""
    atoms: set[Atom] = set()
    if data["robot_at"] is not None:
        atoms.add(robot_at(str(data["robot_at"])))
    hands = data["hands"]
    assert isinstance(hands, dict)
    for hand, obj in hands.items():
        atoms.add(holding(hand, obj) if obj is not None else hand_empty(hand))
    objects = data["objects"]
    assert isinstance(objects, dict)
    atoms.update(object_at(obj, site) for obj, site in objects.items())
    free = data["free_slots"]
    assert isinstance(free, list)
    atoms.update(site_free(s) for s in HANDOVER_SLOTS if s in free)
    return WorldState(frozenset(atoms))


def context_json(request: PlanRequest) -> dict[str, object]:
    gates = sorted({g for r in request.requirements for g in r.gated_by})
    context: dict[str, object] = {
        "trigger": request.trigger,
        "skills": prompt_skills(request).describe(),
        "state": planning_state_json(request.start_state, request.requirements),
        "retained": retained_json(request.retained),
        "requirements": [r.to_json() for r in request.requirements],
    }
    rejoin = rejoin_json(request)
    if rejoin is not None:
        context["rejoin"] = rejoin
    if request.flat_status is not None:
        context["status"] = dict(request.flat_status)
    else:
        nodes = [request.track.get(g) for g in gates]
        context["human_process"] = [
            {"id": n.node_id, "state": n.eta.label, "source": n.source.value, "confirmed": n.confirmed}
            for n in nodes
            if n is not None
        ]
    context["history"] = list(request.history)
    return context


def build_messages(request: PlanRequest) -> list[dict[str, str]]:
    return [
        {"role": "system", "content": system_prompt()},
        {"role": "user", "content": _dumps(context_json(request))},
    ]


def rejection_message(error: Exception) -> dict[str, str]:
    """The user message that returns a rejected plan's validation error to the planner."""
    return {
        "role": "user",
        "content": f"Your plan was rejected: {error}. Reply with the corrected JSON only.",
    }


def plan_json(tasks: tuple[PlannedTask, ...], blocked: str | None = None) -> str:
    """The reply a planner gives for ``tasks`` (what an LLM would have generated)."""
    return _dumps({"tasks": [t.to_json() for t in tasks], "blocked": blocked})
