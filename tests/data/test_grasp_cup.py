"""The cup's side wrap (its GRASP_STYLES entry) lifts it where the wrap 1 cm lower did not."""

import pytest

from roboassist_vla.data.experts import GraspExpert, run_episode
from roboassist_vla.envs.registration import EPISODE_STEPS
from roboassist_vla.envs.tasks import GraspEnv
from roboassist_vla.grasping.styles import with_style


@pytest.fixture(scope="module")
def cup():
    env = GraspEnv("blue_capped_cup", obs_type="state")
    yield env
    env.close()


# Seeds 23 and 28 of bench/experts.py: wrapped 1.5 cm above the cup's origin, 23 slid back out of the
# closing fingers and 28 (a cup at the spawn region's far right corner) was out of the arm's reach, the
# pre-grasp stalling 5 cm high; both with no lift. The entry's wrap, 1 cm higher, lifts both.
@pytest.mark.parametrize("seed", [23, 28])
def test_the_cup_wrap_lifts_the_cup(cup, seed):
    result = run_episode(cup, GraspExpert(cup), seed, EPISODE_STEPS["grasp"])
    assert result.success, result


def test_the_lower_wrap_fails_on_those_seeds(cup):
    # The same seeds with the old offset, so the test above shows the entry's effect, not the seeds'.
    low = with_style("blue_capped_cup", offset=(-0.01, -0.014, 0.015))
    assert not any(
        run_episode(cup, GraspExpert(cup, style=low), s, EPISODE_STEPS["grasp"]).success for s in (23, 28)
    )
