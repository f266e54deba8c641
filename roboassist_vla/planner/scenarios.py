"""Named symbolic-episode scenarios: the paper's experiment families as episode-generator configs.

Each scenario is a :class:`~roboassist_vla.planner.symbolic_episode.SymbolicEpisodeConfig`; they
differ only in which deliveries a trial has and whether / where a request-order update lands. The
noise (missed, delayed and false evidence), skill outcomes, scene disturbances and the task budget
are the generator's defaults in every scenario. Procedures are drawn by the seed from the workflow
file (three procedures, 5-8 needs each).

``single_object``
    One delivery per trial (the paper's single-object reliability test, "across diverse objects"):
    a need drawn by the seed from the procedure; the surgeon still performs the stages up to it. No
    request update.
``multi_object``
    Four consecutive deliveries per trial (the paper's long-horizon multi-object task with four
    ordered subtask checkpoints), starting at a need drawn by the seed. No request update.
``request_order``
    The whole procedure and one request-order update at a uniformly drawn 10-70 % of the nominal
    procedure time, permuting 2-3 undelivered needs of the current or a later stage — including
    runs that start with the delivery the robot is serving next.
``paper_request_order``
    The paper's request-order trial: the whole procedure (multi-stage, multi-object) and one
    request-order update at a uniformly drawn 10-70 % of the nominal procedure time that reorders
    2-3 undelivered deliveries of the current or the next stage.
``request_order_later``
    As ``request_order``, but the update never moves the next delivery: the surgeon re-orders the
    deliveries after the one being served (the paper's request-order trials: multi-object deliveries
    where the update changes the order of later deliveries).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from roboassist_vla.planner.symbolic_episode import SymbolicEpisodeConfig


@dataclass(frozen=True)
class Scenario:
    name: str
    description: str
    config: SymbolicEpisodeConfig

    @property
    def has_update(self) -> bool:
        return self.config.order_update


SCENARIOS: dict[str, Scenario] = {
    s.name: s
    for s in (
        Scenario(
            "single_object",
            "one delivery per trial (a need drawn by the seed), no request update",
            SymbolicEpisodeConfig(order_update=False, needs=1, needs_draw="window"),
        ),
        Scenario(
            "multi_object",
            "four consecutive deliveries per trial, no request update",
            SymbolicEpisodeConfig(order_update=False, needs=4, needs_draw="window"),
        ),
        Scenario(
            "request_order",
            "whole procedure, one order update of 2-3 undelivered needs of a stage (may include the next)",
            SymbolicEpisodeConfig(update_target="any"),
        ),
        Scenario(
            "paper_request_order",
            "whole procedure, one order update of 2-3 undelivered needs of the current or the next stage",
            SymbolicEpisodeConfig(update_target="any", update_stages=2),
        ),
        Scenario(
            "request_order_later",
            "whole procedure, one order update of 2-3 later needs of a stage (never the next delivery)",
            SymbolicEpisodeConfig(update_target="later"),
        ),
    )
}


def scenario(name: str, **overrides: object) -> Scenario:
    """The named scenario, its config with ``overrides`` (e.g. ``latency=...``) applied."""
    if name not in SCENARIOS:
        raise ValueError(f"scenario={name!r} must be one of {list(SCENARIOS)}")
    base = SCENARIOS[name]
    return replace(base, config=replace(base.config, **overrides)) if overrides else base
