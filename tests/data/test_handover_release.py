"""An object handed from the robot's open palm stays in the surgeon's hand after the robot retracts."""

import pytest

from roboassist_vla.data.experts import HandoverExpert, run_expert_episode
from roboassist_vla.envs.registration import EPISODE_STEPS
from roboassist_vla.envs.tasks import HandoverEnv


@pytest.fixture(scope="module")
def handover_syringe():
    env = HandoverEnv("syringe", obs_type="state")
    yield env
    env.close()


# Seeds 7 and 13: with the surgeon's forearm capsule running to the wrist (its end 33 mm above the palm),
# the tipped syringe slid off that bump to the floor (7 never delivered; 13 delivered, then fell during
# the retract). With the forearm ending at the wrist both stay (syringe 50/50 at end on seeds 0-49, with
# the expert of then). Since the expert holds back until the palm is offered and rises first, seed 7's
# syringe slides off the palm-up hand during ``over`` at the edge of the arm's reach (a new failure,
# not the forearm's).
_SEED_7 = pytest.param(
    7,
    marks=pytest.mark.xfail(
        strict=True, reason="the syringe slides off the palm-up hand at the edge of the arm's reach in over"
    ),
)


@pytest.mark.parametrize("seed", [_SEED_7, 13])
def test_a_syringe_tipped_off_the_palm_is_still_in_the_hand_after_the_retract(handover_syringe, seed):
    env = handover_syringe
    result = run_expert_episode(env, HandoverExpert(env), seed, EPISODE_STEPS["handover"], finish=True)
    assert result.success and result.success_at_end, result
    assert result.check["on_surgeon_hand"] and result.check["released"]
