"""Properties of RoboAssist (and FullReplan) over random workflows and noisy update sequences.

Each example runs a whole symbolic episode (random procedure, evidence noise, false detections,
skill failures, a request-order update, scene changes) with the agent wrapped by a checker that
asserts the invariants at every decision cycle.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from roboassist_vla.planner.agent_state import AgentConfig, AgentState
from roboassist_vla.planner.agent_step import RoboAssistAgent, StepResult
from roboassist_vla.planner.baselines.full_replan import full_replan_agent
from roboassist_vla.planner.divergence_point import find_divergence
from roboassist_vla.planner.evidence import ExplicitConfirmation
from roboassist_vla.planner.memory import AddRequest, CancelRequest, OrderUpdate
from roboassist_vla.planner.observations import Dispatch, Observations, TaskFeedback
from roboassist_vla.planner.robot_task import TaskRole, TaskStatus
from roboassist_vla.planner.symbolic_episode import SymbolicEpisodeConfig, run_episode
from roboassist_vla.planner.vocabulary import OBJECTS
from roboassist_vla.planner.workflow_knowledge import DeliveryMode, Procedure

from .conftest import start_world
from .strategies import procedures, workflow_of

SETTINGS = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])

NOISY = SymbolicEpisodeConfig(
    p_false_positive=0.4, p_relocation=0.5, grasp_success=0.85, handover_success=0.9
)


def _order_consistent(tasks, memory) -> dict[str, bool]:
    """For each planned open requirement: are the deliveries planned before it the required ones?"""
    q = [r.req_id for r in memory.open]
    planned = [t.requirement_id for t in tasks if t.status.unfinished and t.role is TaskRole.DELIVER]
    planned = [r for r in planned if r in q]
    return {r: set(planned[:i]) == set(q[: q.index(r)]) for i, r in enumerate(planned)}


def _task_affected(j: int, state: AgentState, world) -> bool:
    """Is task j invalid given the state progressed through the unfinished tasks before it?"""
    task = state.tasks[j]
    reqs = {r.req_id: r for r in state.memory.open}
    if task.requirement_id is not None:
        req = reqs.get(task.requirement_id)
        if req is None or req.key != task.requirement_key:
            return True
        if not _order_consistent(state.tasks, state.memory).get(task.requirement_id, False):
            return True
    if state.phi.gate(task.task_id).invalidated_by(state.track):
        return True
    return task.status is TaskStatus.PENDING and bool(world.unmet(task.precondition))


@dataclass
class Checker:
    """Wraps an agent; asserts the invariants of every cycle."""

    agent: RoboAssistAgent
    dispatched: list[str] = field(default_factory=list)
    completed: list[str] = field(default_factory=list)
    regenerated: int = 0

    @property
    def method(self) -> str:
        return self.agent.method

    def initial_state(self, world, time: float = 0.0) -> AgentState:
        return self.agent.initial_state(world, time)

    def step(self, state: AgentState, obs: Observations) -> StepResult:
        result = self.agent.step(state, obs)
        new = result.state
        # Completed tasks are never repeated or reordered.
        completed = [t.task_id for t in new.tasks if t.status is TaskStatus.COMPLETED]
        assert completed[: len(self.completed)] == self.completed
        self.completed = completed
        for cmd in result.commands:
            if isinstance(cmd, Dispatch):
                # Every dispatched task had g_j = 1 and p_j(s) = 1, and is dispatched once.
                assert cmd.task.task_id not in self.dispatched
                assert new.phi.g(cmd.task.task_id, new.track)
                assert new.world.unmet(cmd.task.precondition) == ()
                self.dispatched.append(cmd.task.task_id)
        for call in result.planning:
            self.regenerated += call.regenerated
            k = call.k_star
            # The retained prefix is unchanged by replanning.
            assert [t.task_id for t in new.tasks[:k]] == [t.task_id for t in state.tasks[:k]]
            assert [t.params for t in new.tasks[:k]] == [t.params for t in state.tasks[:k]]
            if self.agent.config.replanning.value == "residual" and call.trigger != "request_update":
                self._check_k_star(state, obs, k)
            # The committed queue is consistent: preconditions established by prefix + suffix …
            world = new.world
            for task in new.tasks:
                if task.status is TaskStatus.PENDING:
                    assert world.unmet(task.precondition) == (), task
                if task.status.unfinished:
                    world = world.apply(task.effect)
            # … and no divergence remains (unless a requirement is blocked in this very world).
            if new.blocked is None:
                assert find_divergence(new.tasks, new.phi, new.track, new.memory, new.world) is None
        return result

    def _check_k_star(self, state: AgentState, obs: Observations, k: int) -> None:
        """k* is the earliest affected task: every unfinished task before it is valid, it is not."""
        pre, _ = self.agent._perceive(state, obs)
        world = pre.world
        for j, task in enumerate(pre.tasks[:k]):
            if task.status.unfinished:
                assert not _task_affected(j, pre, world), (j, k)
                world = world.apply(task.effect)
        if k < len(pre.tasks):
            uncovered_first = _first_uncovered(pre)
            assert (
                _task_affected(k, pre, world)
                or (uncovered_first is not None and pre.tasks[k].requirement_id in uncovered_first)
                or _leads_to_broken_precondition(pre, world, k)
            ), k
        else:
            assert _first_uncovered(pre) is not None


def _leads_to_broken_precondition(state: AgentState, world, k: int) -> bool:
    """Task k starts a run of pending tasks of one requirement ending at an unmet precondition."""
    rid = state.tasks[k].requirement_id
    for task in state.tasks[k:]:
        if task.status is not TaskStatus.PENDING or task.requirement_id != rid or rid is None:
            return False
        if world.unmet(task.precondition):
            return True
        world = world.apply(task.effect)
    return False


def _first_uncovered(state: AgentState) -> set[str] | None:
    q = [r.req_id for r in state.memory.open]
    planned = {t.requirement_id for t in state.tasks if t.status.unfinished and t.role is TaskRole.DELIVER}
    missing = [i for i, r in enumerate(q) if r not in planned]
    return set(q[missing[0] :]) if missing else None


@SETTINGS
@given(procedure=procedures(), seed=st.integers(0, 10_000))
def test_residual_invariants_hold_every_cycle(procedure: Procedure, seed: int) -> None:
    checker = Checker(RoboAssistAgent(procedure))
    result = run_episode(checker, seed, NOISY, workflow_of(procedure))
    assert "precondition failed" not in result.failure


@SETTINGS
@given(procedure=procedures(), seed=st.integers(0, 10_000))
def test_full_replan_invariants_hold_every_cycle(procedure: Procedure, seed: int) -> None:
    run_episode(Checker(full_replan_agent(procedure)), seed, NOISY, workflow_of(procedure))


@dataclass
class Comparator(Checker):
    """Runs RoboAssist and, on the very same (state, observations), FullReplan, every cycle."""

    full: RoboAssistAgent | None = None
    compared: int = 0

    def step(self, state: AgentState, obs: Observations) -> StepResult:
        result = super().step(state, obs)
        assert self.full is not None
        other = self.full.step(state, obs)
        if result.planning and other.planning:
            self.compared += 1
            # Residual re-plans no more tasks than FullReplan from the same state …
            assert result.planning[0].regenerated <= other.planning[0].regenerated

            # … and both committed queues make the same deliveries in the same order.
            def deliveries(s: AgentState) -> list[str | None]:
                return [
                    t.requirement_id for t in s.tasks if t.status.unfinished and t.role is TaskRole.DELIVER
                ]

            assert deliveries(result.state) == deliveries(other.state)
        return result


@SETTINGS
@given(procedure=procedures(), seed=st.integers(0, 10_000), lookahead=st.integers(0, 3))
def test_full_replan_and_residual_reach_the_same_deliveries(
    procedure: Procedure, seed: int, lookahead: int
) -> None:
    wf = workflow_of(procedure)
    agent_cfg = AgentConfig(anticipation_stages=lookahead)
    residual = Comparator(
        RoboAssistAgent(procedure, config=agent_cfg), full=full_replan_agent(procedure, config=agent_cfg)
    )
    run_episode(residual, seed, NOISY, wf)
    assert residual.compared >= 1


@SETTINGS
@given(procedure=procedures(), data=st.data())
def test_invariants_under_random_update_sequences(procedure: Procedure, data: st.DataObject) -> None:
    """A perfect executor, prompt evidence, and a random sequence of reorders, cancels and additions."""
    objects = [n.obj for n in procedure.needs]
    spare = [o for o in OBJECTS if o not in objects]
    update = st.one_of(
        st.permutations(objects).flatmap(
            lambda p: st.integers(2, max(2, len(p))).map(lambda k: ("order", p[:k]))
        ),
        st.sampled_from(objects).map(lambda o: ("cancel", (o,))),
        st.sampled_from(spare or objects).map(lambda o: ("add", (o,))),
    )
    schedule = dict(data.draw(st.lists(st.tuples(st.integers(1, 60), update), max_size=5), label="updates"))
    checker = Checker(RoboAssistAgent(procedure))
    state = checker.initial_state(start_world(procedure))
    for t in range(1, 160):
        running = state.executing
        feedback = ()
        if running is not None:
            world = state.world.apply(running.effect)
            feedback = (TaskFeedback(running.task_id, TaskStatus.COMPLETED, world),)
        stage = state.memory.stage_index
        evidence = ()
        if stage < len(procedure.stages) and t % 3 == 0:
            evidence = (ExplicitConfirmation(procedure.stages[stage].completion.node_id, True, float(t)),)
        updates = ()
        if t in schedule:
            kind, objs = schedule[t]
            updates = (
                OrderUpdate(objs, t)
                if kind == "order"
                else CancelRequest(objs[0], t)
                if kind == "cancel"
                else AddRequest(objs[0], DeliveryMode.HANDOVER, (), t),
            )
        state = checker.step(state, Observations(float(t), evidence, updates, feedback)).state
    # Completed deliveries are never repeated.
    done = [
        t.requirement_id
        for t in state.tasks
        if t.status is TaskStatus.COMPLETED and t.role is TaskRole.DELIVER
    ]
    assert len(done) == len(set(done))
    assert set(done) == state.memory.delivered
    # Live: with a perfect executor everything still required gets delivered (unless blocked).
    if state.blocked is None and state.aborted is None:
        assert state.memory.open == ()
        assert len(done) == len(state.memory.requirements) - len(state.memory.canceled)
