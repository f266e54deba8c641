"""Validation of planner output: nothing reaches the executor unless it passes here.

``parse_plan`` checks the reply against the schema generated from K (known skill, exactly the
declared parameters, values in their domains). ``check_plan`` then checks the plan against the
request: progressing the start state through the tasks, each precondition p_j holds when the task
is reached, and the delivery tasks serve exactly the requested requirements, once each, in the
required order, with the right object and delivery mode; and the tasks the request keeps after
the plan (residual replanning's rejoin point) still run from the state the plan leaves.
"""

from __future__ import annotations

import json

from roboassist_vla.planner.backends.base import PlannedTask, PlanRequest
from roboassist_vla.planner.exceptions import InvalidPlanJSON, PlanValidationError, RejoinError
from roboassist_vla.planner.robot_task import TaskRole
from roboassist_vla.planner.skills import SkillLibrary
from roboassist_vla.planner.vocabulary import is_slot
from roboassist_vla.planner.workflow_knowledge import DeliveryMode


def parse_blocked(text: str) -> str | None:
    """The optional ``blocked`` requirement id of a reply already accepted by :func:`parse_plan`."""
    blocked = json.loads(text).get("blocked")
    if blocked is not None and not isinstance(blocked, str):
        raise InvalidPlanJSON("blocked", "expected a requirement id or null", text)
    return blocked


def parse_plan(text: str, skills: SkillLibrary) -> tuple[PlannedTask, ...]:
    """Parse a JSON reply into tasks.

    Raises :class:`InvalidPlanJSON`, :class:`UnknownSkill` or :class:`InvalidParameter`.
    """
    try:
        data = json.loads(text)
    except (json.JSONDecodeError, TypeError) as err:
        raise InvalidPlanJSON("<root>", f"not valid JSON ({err})", str(text)) from None
    if not isinstance(data, dict) or not isinstance(data.get("tasks"), list):
        raise InvalidPlanJSON("tasks", "expected an object with a list 'tasks'", text)
    if set(data) - {"tasks", "blocked"}:
        raise InvalidPlanJSON("<root>", f"unexpected keys {sorted(set(data) - {'tasks', 'blocked'})}", text)
    tasks = []
    for i, item in enumerate(data["tasks"]):
        if not isinstance(item, dict):
            raise InvalidPlanJSON(f"tasks[{i}]", "expected an object", text)
        extra = set(item) - {"skill", "params", "requirement", "role"}
        if extra:
            raise InvalidPlanJSON(f"tasks[{i}]", f"unexpected keys {sorted(extra)}", text)
        skill, params = item.get("skill"), item.get("params", {})
        if not isinstance(skill, str):
            raise InvalidPlanJSON(f"tasks[{i}].skill", "expected a string", text)
        if not isinstance(params, dict):
            raise InvalidPlanJSON(f"tasks[{i}].params", "expected an object", text)
        requirement = item.get("requirement")
        if requirement is not None and not isinstance(requirement, str):
            raise InvalidPlanJSON(f"tasks[{i}].requirement", "expected a string or null", text)
        try:
            role = TaskRole(item.get("role", TaskRole.PREPARE.value))
        except ValueError:
            raise InvalidPlanJSON(
                f"tasks[{i}].role", f"must be one of {[r.value for r in TaskRole]}", text
            ) from None
        tasks.append(PlannedTask(skill, skills.check_params(skill, params), requirement, role))
    return tuple(tasks)


def check_plan(tasks: tuple[PlannedTask, ...], request: PlanRequest, blocked: str | None = None) -> None:
    """Raise :class:`PlanValidationError` unless ``tasks`` serves the request from its start state.

    With ``blocked`` set, the plan may stop before that requirement (it could not be planned); the
    requirements before it must still all be delivered.
    """
    wanted = [r.req_id for r in request.requirements]
    if blocked is not None:
        if blocked not in wanted:
            raise PlanValidationError(None, "blocked", f"{blocked!r} is not a requested requirement")
        wanted = wanted[: wanted.index(blocked)]
    reqs = {r.req_id: r for r in request.requirements}
    state = request.start_state
    delivered: list[str] = []
    for i, task in enumerate(tasks):
        spec = request.skills.spec(task.skill)
        pre, eff = spec.semantics(dict(task.params))
        unmet = state.unmet(pre)
        if unmet:
            raise PlanValidationError(
                i, "skill", f"{task.skill} precondition fails: {'; '.join(map(str, unmet))}"
            )
        if task.requirement_id is not None and task.requirement_id not in reqs:
            raise PlanValidationError(i, "requirement", f"{task.requirement_id!r} was not requested")
        if task.role is TaskRole.DELIVER:
            req = reqs.get(task.requirement_id or "")
            if req is None:
                raise PlanValidationError(i, "requirement", "a delivery must name its requirement")
            params = dict(task.params)
            ok = (
                req.mode is DeliveryMode.HANDOVER
                and task.skill == "handover"
                and params.get("object") == req.obj
            ) or (
                req.mode is DeliveryMode.PLACE
                and task.skill == "place"
                and params.get("object") == req.obj
                and is_slot(str(params.get("site")))
            )
            if not ok:
                raise PlanValidationError(i, "skill", f"does not deliver {req.obj} by {req.mode.value}")
            delivered.append(req.req_id)
        state = state.apply(eff)
    if delivered != wanted:
        raise PlanValidationError(
            None, "tasks", f"deliveries {delivered} must be exactly {wanted} in this order"
        )
    if blocked is None:
        for kept in request.kept_after:
            unmet = state.unmet(kept.precondition)
            if unmet:
                raise RejoinError(
                    None,
                    "tasks",
                    f"kept task {kept.task_id} ({kept.skill}) then fails: {'; '.join(map(str, unmet))}",
                )
            state = state.apply(kept.effect)
