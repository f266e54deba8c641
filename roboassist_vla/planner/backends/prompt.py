"""The serialized planning context C_t sent to a planner (and counted for deterministic runs).

The same builder serves every method, so token differences come only from what each method asks
to regenerate (residual: the suffix after k*; FullReplan: every pending task; Reactive: the
remaining plan over its flat context), never from different wording.
"""

from __future__ import annotations

import json
from functools import cache

from roboassist_vla.planner.backends.base import PlannedTask, PlanRequest
from roboassist_vla.planner.skills import SkillLibrary


def _dumps(obj: object) -> str:
    return json.dumps(obj, separators=(",", ":"), ensure_ascii=False)


@cache
def system_prompt(skills: SkillLibrary) -> str:
    return (
        "You are the task-level planner of a humanoid surgical assistant. Plan robot tasks that deliver the "
        "listed requirements in the given order, starting from `state`. Retained tasks run first; do not "
        "repeat them. Each delivery is one handover or place task with role 'deliver'; navigation, grasps "
        "and stowing have role 'prepare' or 'stow'. Every task's physical precondition must hold when it "
        "is reached. Human readiness is handled by gates, not by you. If a requirement cannot be served "
        "(its object is nowhere), stop before it and name it in 'blocked'. Reply with JSON only: "
        '{"tasks":[{"skill":...,"params":{...},"requirement":<id or null>,"role":...}],"blocked":null}.\n'
        "Skills: " + "; ".join(skills.describe())
    )


def task_signature(skill: str, params: dict[str, object]) -> str:
    """``grasp_gauze(right,sterile_table)``: a retained task as context, in as few tokens as it takes."""
    return f"{skill}({','.join(str(v) for v in params.values())})"


def context_json(request: PlanRequest) -> dict[str, object]:
    gates = sorted({g for r in request.requirements for g in r.gated_by})
    context: dict[str, object] = {
        "trigger": request.trigger,
        "state": request.start_state.to_json(),
        "retained": [task_signature(t.skill, t.params_dict) for t in request.retained],
        "requirements": [r.to_json() for r in request.requirements],
    }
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
        {"role": "system", "content": system_prompt(request.skills)},
        {"role": "user", "content": _dumps(context_json(request))},
    ]


def plan_json(tasks: tuple[PlannedTask, ...], blocked: str | None = None) -> str:
    """The reply a planner gives for ``tasks`` (what an LLM would have generated)."""
    return _dumps({"tasks": [t.to_json() for t in tasks], "blocked": blocked})
