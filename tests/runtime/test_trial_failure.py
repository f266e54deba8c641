"""The deployment trial's verdict (the paper's success rule), on hand-made delivery records."""

from __future__ import annotations

import pytest

from roboassist_vla.envs.predicates import Delivery
from roboassist_vla.runtime.deployment import trial_failure

NEEDS = (("gauze", "handover"), ("surgical_instrument", "handover"))
BUDGET_S = 171.0


def _deliveries(*times: float) -> list[Delivery]:
    return [Delivery(obj, mode, t) for (obj, mode), t in zip(NEEDS, times, strict=False)]


def test_every_delivery_within_the_budget_succeeds_though_the_run_went_on_past_it() -> None:
    # Deployment seed 0 of session 12: the instrument delivered at 165 s, the retract ran past 171 s.
    assert trial_failure(NEEDS, _deliveries(67.0, 165.0), [], False, BUDGET_S) == ""


def test_a_delivery_after_the_budget_fails_naming_it() -> None:
    failure = trial_failure(NEEDS, _deliveries(67.0, 171.5), [], False, BUDGET_S)
    assert failure == "over the task budget: surgical_instrument delivered after 171 s"


def test_a_missing_delivery_fails_and_says_where_the_run_was_cut() -> None:
    failure = trial_failure(NEEDS, _deliveries(67.0), [], False, BUDGET_S, stopped_at_s=120.0)
    assert failure == (
        "deliveries ['gauze'] vs required ['gauze', 'surgical_instrument'] (stopped at max_sim_s=120.0 s)"
    )


def test_wrong_order_fails() -> None:
    swapped = [Delivery("surgical_instrument", "handover", 60.0), Delivery("gauze", "handover", 120.0)]
    assert trial_failure(NEEDS, swapped, [], False, BUDGET_S).startswith("deliveries ")


@pytest.mark.parametrize(
    ("early", "fell", "expected"),
    [
        (["gauze"], False, "unplanned assistance: gauze delivered before its gate was met"),
        ([], True, "the robot fell"),
        (["gauze"], True, "the robot fell"),
    ],
)
def test_a_fall_or_unplanned_assistance_fails_even_with_every_delivery(early, fell, expected) -> None:
    assert trial_failure(NEEDS, _deliveries(67.0, 165.0), early, fell, BUDGET_S) == expected
