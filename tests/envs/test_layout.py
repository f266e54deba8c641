"""The action layout finds entries by name: what the runtime uses instead of ``13 * side`` arithmetic."""

import pytest

from roboassist_vla.envs.layout import BASE_COMMAND, BASE_STATE, ActionLayout, hand_actuator_names
from roboassist_vla.sim.robot import LEFT_ARM_JOINTS, RIGHT_ARM_JOINTS

WORKFLOW = ActionLayout("both", base=True)  # the deployment env's layout


def test_each_side_is_its_arm_then_its_hand_and_the_base_command_comes_last() -> None:
    for k, (side, arm) in enumerate((("left", LEFT_ARM_JOINTS), ("right", RIGHT_ARM_JOINTS))):
        assert WORKFLOW.action_index(arm) == list(range(13 * k, 13 * k + 7))
        assert WORKFLOW.action_index(hand_actuator_names(side)) == list(range(13 * k + 7, 13 * k + 13))
    assert WORKFLOW.action_index(BASE_COMMAND) == [26, 27, 28]
    assert WORKFLOW.state_index(BASE_STATE) == [26, 27, 28]


@pytest.mark.parametrize("arms", ["right", "left", "both"])
def test_a_per_skill_layout_maps_into_the_workflow_layout_in_its_own_order(arms) -> None:
    view = ActionLayout(arms)
    index = WORKFLOW.action_index(view.motor_names())
    assert [WORKFLOW.action_names()[i] for i in index] == list(view.motor_names())
    state = WORKFLOW.state_index(view.state_names())
    assert [WORKFLOW.state_names()[i] for i in state] == list(view.state_names())


def test_a_name_the_layout_lacks_is_refused() -> None:
    with pytest.raises(KeyError, match="left_elbow_joint"):
        ActionLayout("right").action_index(["left_elbow_joint"])
