"""The affected window: residual replanning keeps the still-valid tail, regenerates no more than
FullReplan, and never interrupts an executing task the new plan still needs (random workflows)."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from roboassist_vla.planner.affected_window import entry_facts, tail_holds
from roboassist_vla.planner.agent_state import AgentState
from roboassist_vla.planner.agent_step import RoboAssistAgent, StepResult, still_needed
from roboassist_vla.planner.baselines.full_replan import full_replan_agent
from roboassist_vla.planner.memory import OrderUpdate
from roboassist_vla.planner.observations import Interrupt, Observations
from roboassist_vla.planner.robot_task import TaskRole, TaskStatus
from roboassist_vla.planner.symbolic_episode import SymbolicEpisodeConfig, run_episode
from roboassist_vla.planner.workflow_knowledge import Procedure

from .conftest import run_until_blocked, start_world
from .strategies import procedures, workflow_of

SETTINGS = settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
NOISY = SymbolicEpisodeConfig(p_false_positive=0.3, p_relocation=0.4, grasp_success=0.9)


@dataclass
class SpliceChecker:
    """Runs RoboAssist; re-runs FullReplan on each replanning cycle's input; checks the splice."""

    agent: RoboAssistAgent
    full: RoboAssistAgent
    kept_total: int = 0
    cycles: int = 0
    interrupts: list[tuple[str, bool]] = field(default_factory=list)

    @property
    def method(self) -> str:
        return self.agent.method

    def initial_state(self, world, time: float = 0.0) -> AgentState:
        return self.agent.initial_state(world, time)

    def step(self, state: AgentState, obs: Observations) -> StepResult:
        result = self.agent.step(state, obs)
        if obs.updates and state.executing is not None:
            self._check_order_update(state, obs, result)
        if not result.planning:
            return result
        perceived, _ = self.agent._perceive(state, obs)
        full = self.full.step(state, obs)
        if full.planning:
            # Residual replanning never regenerates more tasks than FullReplan on the same input.
            assert sum(c.regenerated for c in result.planning) <= sum(c.regenerated for c in full.planning)
        self.cycles += 1
        call = result.planning[-1]
        new = result.state
        kept = new.tasks[len(new.tasks) - call.kept :] if call.kept else ()
        self.kept_total += len(kept)
        old = {t.task_id: t for t in perceived.tasks}
        for task in kept:
            # The tail is the old tasks themselves: same ids, parameters, gates, still pending.
            assert task.task_id in old and old[task.task_id].params == task.params
            assert task.status is TaskStatus.PENDING
            assert new.phi.gate(task.task_id) == perceived.phi.gate(task.task_id)
            assert not new.phi.gate(task.task_id).invalidated_by(new.track)
        window = new.tasks[len(new.tasks) - call.kept - call.regenerated : len(new.tasks) - call.kept]
        regenerated_for = {t.requirement_id for t in window}
        new_ids = {t.task_id for t in new.tasks}
        open_reqs = {r.req_id: r for r in new.memory.open}
        if new.blocked is not None:
            # A requirement that could not be planned: nothing at or after it can be delivered in order.
            order = list(open_reqs)
            for rid in order[order.index(new.blocked[0]) :]:
                del open_reqs[rid]
        for task in perceived.tasks:
            if task.status is not TaskStatus.PENDING or task.task_id in new_ids:
                continue
            # Every dropped pending task was regenerated (its requirement is in the window) or invalid.
            req = open_reqs.get(task.requirement_id or "")
            valid = (
                req is not None
                and task.requirement_key in ((), req.key)
                and not perceived.phi.gate(task.task_id).invalidated_by(new.track)
            )
            assert not valid or task.requirement_id in regenerated_for, task
        # The whole committed queue runs: prefix, window and kept tail progress without a failed precondition.
        world = new.world
        pending = []
        for task in new.tasks:
            if task.status is TaskStatus.PENDING:
                pending.append(task)
            elif task.status.unfinished:
                world = world.apply(task.effect)
        assert tail_holds(world, tuple(pending))
        return result

    def _check_order_update(self, state: AgentState, obs: Observations, result: StepResult) -> None:
        """A request-order change interrupts the executing task only when the new plan no longer needs it."""
        perceived, _ = self.agent._perceive(state, obs)
        running = perceived.executing
        if running is None:
            return
        interrupted = any(isinstance(c, Interrupt) and c.task_id == running.task_id for c in result.commands)
        needed = still_needed(running, perceived, self.agent.skills.hands)
        self.interrupts.append((running.skill, interrupted))
        if needed:
            assert not interrupted, running
            assert result.state.executing is not None and result.state.executing.task_id == running.task_id
        if running.role is not TaskRole.DELIVER and perceived.memory.requirement(
            running.requirement_id or ""
        ):
            req = perceived.memory.requirement(running.requirement_id or "")
            if req is not None and req.req_id in {r.req_id for r in perceived.memory.open}:
                revoked = perceived.phi.gate(running.task_id).invalidated_by(perceived.track)
                # ... or it is the grasp that would leave no free hand for an object due before it.
                world, hands = perceived.world, self.agent.skills.hands
                earlier = [r for r in perceived.memory.open if r.req_id != req.req_id]
                earlier = earlier[: [r.req_id for r in perceived.memory.open].index(req.req_id)]
                last_hand = (
                    running.skill == f"grasp_{req.obj}"
                    and any(world.hand_of(r.obj) is None for r in earlier)
                    and sum(h in hands for h in world.free_hands()) <= 1
                )
                assert revoked or last_hand or not interrupted, running


@SETTINGS
@given(procedures(), st.integers(0, 10_000), st.sampled_from(["any", "later"]))
def test_splice_keeps_valid_tail_and_never_regenerates_more_than_full_replan(
    procedure: Procedure, seed: int, target: str
) -> None:
    checker = SpliceChecker(RoboAssistAgent(procedure), full_replan_agent(procedure))
    run_episode(checker, seed, replace(NOISY, update_target=target), workflow_of(procedure))  # type: ignore[arg-type]


def test_a_swap_in_the_middle_keeps_every_later_task(excision: Procedure) -> None:
    """The paper's procedure, whole queue planned: swapping the instrument and the gauze regenerates the
    gauze's block only, in front of the instrument's; the instrument's block and every task of the
    excision stage's deliveries are kept as they were."""
    agent = RoboAssistAgent(excision)
    state = agent.step(agent.initial_state(start_world(excision)), Observations(0.0)).state
    before = state.tasks
    update = Observations(1.0, updates=(OrderUpdate(("gauze", "surgical_instrument"), 1.0),))
    result = agent.step(state, update)
    assert not any(isinstance(c, Interrupt) for c in result.commands)
    call = result.planning[-1]
    after = result.state.tasks
    later = [t for t in before if t.requirement_id in ("excision.aluminum_box", "excision.syringe")]
    instrument = [t for t in before if t.requirement_id == "disinfection.surgical_instrument"]
    assert later and after[len(after) - len(later) :] == tuple(later)
    assert call.kept == len(instrument) + len(later)
    assert {t.requirement_id for t in after[-call.kept - call.regenerated : -call.kept]} == {
        "disinfection.gauze"
    }
    full = full_replan_agent(excision).step(state, update)
    assert call.regenerated < full.planning[-1].regenerated
    deliveries = [t.param("object") for t in after if t.role is TaskRole.DELIVER]
    assert deliveries.index("gauze") + 1 == deliveries.index("surgical_instrument")


def test_entry_facts_name_what_the_tail_needs_from_the_window(excision: Procedure) -> None:
    agent = RoboAssistAgent(excision)
    state, _, _ = run_until_blocked(agent, agent.initial_state(start_world(excision)), 0.0, limit=1)
    tail = tuple(t for t in state.tasks if t.status is TaskStatus.PENDING)[-4:]
    needs = entry_facts(tail, frozenset({"hand_empty", "holding", "site_free"}))
    assert needs and all(a[0] in ("hand_empty", "holding", "site_free") for a in needs)
    assert all(a not in t.effect.add for a in needs for t in tail[:1])
