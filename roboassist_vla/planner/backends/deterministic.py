"""Deterministic planner backend: workflow-driven task generation from the symbolic state.

For each requirement r (in the required order), starting from the request's start state s:

    if no hand holds r.obj:
        if no hand is free: stow the held object needed latest (navigate to the sterile table, place)
        navigate to the object's site (unless there) and grasp_<obj> with a free hand
    handover: navigate to the operating table (unless there), handover(obj, hand)
    place:    navigate to the handover table (unless there), place(obj, hand, first free slot)

progressing s through each task's effect. A requirement whose object is on no site and in no hand
cannot be served: the plan stops before it and reports it as ``blocked``. The prompt an LLM would
have been sent and the JSON it would have replied are counted with the real tokenizer, so
deterministic runs report comparable token usage (with the static system prompt counted as
cached input for every call of a session after its first).
"""

from __future__ import annotations

from dataclasses import dataclass

from roboassist_vla.planner.backends.base import PlannedTask, PlanRequest, PlanResult
from roboassist_vla.planner.backends.prompt import build_messages, plan_json
from roboassist_vla.planner.backends.tokens import TokenCounter, TokenUsage
from roboassist_vla.planner.memory import Requirement
from roboassist_vla.planner.robot_task import ParamValue, TaskRole
from roboassist_vla.planner.vocabulary import (
    HANDOVER_TABLE,
    OPERATING_TABLE,
    STERILE_TABLE,
    grasp_skill,
    site_location,
)
from roboassist_vla.planner.workflow_knowledge import DeliveryMode
from roboassist_vla.planner.world_state import WorldState


@dataclass(frozen=True)
class DeterministicConfig:
    """Options of the deterministic backend (draccus-compatible)."""

    #: Tokenizer vocabulary used to count what an LLM would have been sent.
    token_encoding: str = "o200k_base"


class _Builder:
    def __init__(self, request: PlanRequest, state: WorldState) -> None:
        self.request = request
        self.state = state
        self.tasks: list[PlannedTask] = []

    def add(self, skill: str, params: dict[str, ParamValue], req: Requirement | None, role: TaskRole) -> None:
        theta = self.request.skills.check_params(skill, params)
        _, effect = self.request.skills.spec(skill).semantics(dict(theta))
        self.tasks.append(PlannedTask(skill, theta, req.req_id if req else None, role))
        self.state = self.state.apply(effect)

    def go(self, location: str, req: Requirement, role: TaskRole = TaskRole.PREPARE) -> None:
        if self.state.robot_location != location:
            self.add("navigate", {"target": location}, req, role)

    def free_a_hand(self, req: Requirement, upcoming: list[str]) -> str:
        usable = self.request.skills.hands
        free = [h for h in self.state.free_hands() if h in usable]
        if free:
            return free[0]

        def rank(hand: str) -> int:
            obj = self.state.held_by(hand)
            return upcoming.index(obj) if obj in upcoming else len(upcoming)

        hand = max(usable, key=rank)
        obj = self.state.held_by(hand)
        assert obj is not None
        self.go(STERILE_TABLE, req, TaskRole.STOW)
        self.add("place", {"object": obj, "hand": hand, "site": STERILE_TABLE}, req, TaskRole.STOW)
        return hand

    def serve(self, req: Requirement, upcoming: list[str]) -> bool:
        hand = self.state.hand_of(req.obj)
        if hand is None:
            site = self.state.site_of(req.obj)
            if site is None:
                return False
            hand = self.free_a_hand(req, upcoming)
            self.go(site_location(site), req)
            self.add(grasp_skill(req.obj), {"hand": hand, "site": site}, req, TaskRole.PREPARE)
        if req.mode is DeliveryMode.HANDOVER:
            self.go(OPERATING_TABLE, req)
            self.add("handover", {"object": req.obj, "hand": hand}, req, TaskRole.DELIVER)
            return True
        slots = self.state.free_slots()
        if not slots:
            return False
        self.go(HANDOVER_TABLE, req)
        self.add("place", {"object": req.obj, "hand": hand, "site": slots[0]}, req, TaskRole.DELIVER)
        return True


class DeterministicBackend:
    """Default backend: fast, offline, used in tests and symbolic runs."""

    name = "deterministic"

    def __init__(self, config: DeterministicConfig | None = None) -> None:
        self.config = config or DeterministicConfig()
        self.counter = TokenCounter(self.config.token_encoding)

    def plan(self, request: PlanRequest) -> PlanResult:
        builder = _Builder(request, request.start_state)
        order = [r.obj for r in request.requirements]
        for k, req in enumerate(request.requirements):
            mark = len(builder.tasks)
            if not builder.serve(req, order[k + 1 :]):
                return PlanResult(tuple(builder.tasks[:mark]), blocked=req.req_id)
        return PlanResult(tuple(builder.tasks))

    def account(self, request: PlanRequest, result: PlanResult) -> TokenUsage:
        if result.usage is not None:
            return result.usage
        messages = build_messages(request)
        # The system message is the static prefix; once a session has sent it, it is served cached.
        cached = self.counter.count_message(messages[0]) if request.prefix_cached else 0
        return TokenUsage(
            self.counter.count_messages(messages),
            self.counter.count(plan_json(result.tasks, result.blocked)),
            cached,
        )
