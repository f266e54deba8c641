"""A release expert (place, handover) keeps the hand shape the object is held with.

The deployment's grasp skill may hold an object in its class's alternate style (the instrument's
lateral pinch, eased); the per-skill experts assume the primary style's closed hand. The skill hands
the expert the hand targets it holds with (:meth:`ExpertView.hold_hand`), and the expert opens from
that shape, never jumping to another first.
"""

from __future__ import annotations

import numpy as np
import pytest

from roboassist_vla.control import HandController
from roboassist_vla.data.experts.handover import HandoverExpert
from roboassist_vla.envs.workflow import WorkflowEnv
from roboassist_vla.grasping.styles import GRASP_STYLES
from roboassist_vla.runtime.expert_view import ExpertView

HELD = (0.97, 0.7, 0.95, 0.6, 0.6, 0.0)  # the instrument's eased lateral pinch, read in a deployment


@pytest.fixture(scope="module")
def workflow():
    env = WorkflowEnv(procedure="minor_excision", base="kinematic", obs_type="state", arms="both")
    env.reset(seed=0)
    yield env
    env.close()


def _hold_action(env: WorkflowEnv, fractions: tuple[float, ...]) -> np.ndarray:
    hands = HandController(env.model, env.scene.robot)
    targets = hands.fraction_targets("right", fractions)
    action = np.zeros(env.action_space.shape)
    action[env.layout.action_index(tuple(targets))] = list(targets.values())
    return action


def test_the_view_reads_the_held_hand_shape_from_the_hold_action(workflow) -> None:
    view = ExpertView(workflow, "surgical_instrument")
    assert view.held_start.hand_fractions is None
    view.hold_hand(_hold_action(workflow, HELD))
    np.testing.assert_allclose(view.held_start.hand_fractions, HELD, atol=1e-6)
    assert view.held_start.kind == "grasp"


def test_the_handover_expert_holds_with_that_shape_else_the_primary_style(workflow) -> None:
    view = ExpertView(workflow, "surgical_instrument")
    expert = HandoverExpert(view)
    expert.reset(0)
    hands = HandController(workflow.model, workflow.scene.robot)
    primary = list(hands.fraction_targets("right", GRASP_STYLES["surgical_instrument"].closed).values())
    np.testing.assert_allclose(expert.hand_targets(), primary)
    view.hold_hand(_hold_action(workflow, HELD))
    np.testing.assert_allclose(expert.hand_targets(), list(hands.fraction_targets("right", HELD).values()))
    expert._opening = 0.5  # half open: half of each held fraction
    half = tuple(f * 0.5 for f in HELD)
    np.testing.assert_allclose(expert.hand_targets(), list(hands.fraction_targets("right", half).values()))
