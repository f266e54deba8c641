"""Named scenarios: the paper's experiment families as episode configs, and where updates land."""

from __future__ import annotations

from dataclasses import replace

import pytest

from roboassist_vla.planner.agent_step import RoboAssistAgent
from roboassist_vla.planner.latency_model import LLMLatencyModel
from roboassist_vla.planner.memory import OrderUpdate
from roboassist_vla.planner.scenarios import SCENARIOS, scenario
from roboassist_vla.planner.symbolic_episode import SymbolicEpisodeConfig, _Episode, draw_episode, run_episode
from roboassist_vla.planner.workflow_knowledge import default_workflow

WF = default_workflow()


def test_single_and_multi_object_trials_have_their_deliveries_and_no_update() -> None:
    objects = set()
    for name, n in (("single_object", 1), ("multi_object", 4)):
        config = SCENARIOS[name].config
        for seed in range(30):
            spec = draw_episode(seed, config, WF)
            needs = spec.procedure.needs
            assert len(needs) == n and spec.update_at is None
            full = WF.procedure(spec.procedure.procedure_id)
            ids = [x.need_id for x in full.needs]
            start = ids.index(needs[0].need_id)
            assert [x.need_id for x in needs] == ids[start : start + n]  # consecutive, in workflow order
            assert len(spec.procedure.stages) == needs[-1].stage_index + 1  # ends with the last delivery
            if n == 1:
                objects.add(needs[0].obj)
    assert len(objects) >= 5  # diverse objects across single-object trials
    assert draw_episode(7, SCENARIOS["multi_object"].config, WF) == draw_episode(
        7, SCENARIOS["multi_object"].config, WF
    )


def _update_moves_next_delivery(config: SymbolicEpisodeConfig, seed: int) -> bool | None:
    """Whether the order update drawn for ``seed`` moves the next undelivered need (None: no update)."""
    spec = draw_episode(seed, config, WF)
    episode = _Episode(spec, config, RoboAssistAgent(spec.procedure))
    episode.delivered = [spec.procedure.needs[0].need_id]  # one delivery done, as mid-trial
    before = [n.need_id for n in episode.required if n.need_id not in episode.delivered]
    episode.on_order_update()
    if not episode.updates:
        return None
    (update,) = episode.updates
    assert isinstance(update, OrderUpdate) and 2 <= len(update.order) <= 3
    after = [n.need_id for n in episode.required if n.need_id not in episode.delivered]
    assert sorted(after) == sorted(before) and after != before
    return after[0] != before[0]


def test_request_order_later_never_moves_the_next_delivery() -> None:
    later = [_update_moves_next_delivery(SCENARIOS["request_order_later"].config, s) for s in range(40)]
    anywhere = [_update_moves_next_delivery(SCENARIOS["request_order"].config, s) for s in range(40)]
    assert not any(later) and sum(m is False for m in later) >= 30
    assert any(anywhere)  # the unrestricted scenario does move it sometimes


def test_scenario_overrides_and_bad_names() -> None:
    model = LLMLatencyModel(decode_tokens_per_s=40.0)
    sc = scenario("request_order_later", latency=model)
    assert sc.config.latency is model and sc.config.update_target == "later" and sc.has_update
    with pytest.raises(ValueError, match="scenario"):
        scenario("nope")
    for bad in ({"needs": -1}, {"needs_draw": "x"}, {"update_target": "x"}, {"update_window": (0.5, 0.2)}):
        with pytest.raises(ValueError, match=next(iter(bad))):
            replace(SymbolicEpisodeConfig(), **bad)  # type: ignore[arg-type]


def test_update_lands_in_the_configured_window() -> None:
    config = replace(SCENARIOS["request_order"].config, update_window=(0.5, 0.5))
    for seed in range(5):
        spec = draw_episode(seed, config, WF)
        nominal = sum(s.expected_duration_s for s in spec.procedure.stages)
        assert spec.update_at == pytest.approx(0.5 * nominal)
        assert run_episode(RoboAssistAgent(spec.procedure), seed, config, WF).update_time is not None


def test_latency_model_is_explicit() -> None:
    spec = draw_episode(0, SymbolicEpisodeConfig(), WF)
    call = run_episode(RoboAssistAgent(spec.procedure), 0, SymbolicEpisodeConfig(), WF).planning_calls[1]
    m = LLMLatencyModel(overhead_s=0.5, prefill_tokens_per_s=1000.0, decode_tokens_per_s=50.0)
    assert m.call_time(call) == pytest.approx(0.5 + call.input_tokens / 1000.0 + call.output_tokens / 50.0)
    assert m.call_time(replace(call, attempts=3)) == pytest.approx(
        m.call_time(call) + 1.0
    )  # overhead per attempt
    assert LLMLatencyModel(source="measured").call_time(call) == call.latency_s
    for bad in ({"source": "guess"}, {"overhead_s": -1.0}, {"prefill_tokens_per_s": 0.0}):
        with pytest.raises(ValueError, match=next(iter(bad))):
            LLMLatencyModel(**bad)  # type: ignore[arg-type]
