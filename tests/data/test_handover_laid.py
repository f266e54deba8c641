"""The gauze, as wide as the surgeon's palm, is laid flat in the hand and is still there after the retract;
the other palm-start classes keep their tip-and-retract release (no ``lay``)."""

import math

import numpy as np
import pytest

from roboassist_vla.data.experts import HandoverExpert, run_expert_episode
from roboassist_vla.envs.registration import EPISODE_STEPS
from roboassist_vla.envs.tasks import HandoverEnv


@pytest.fixture(scope="module")
def handover_gauze():
    env = HandoverEnv("gauze", obs_type="state")
    yield env
    env.close()


def _phases(env: HandoverEnv, seed: int) -> list[str]:
    """The expert's phase at every control step of seed ``seed``, until it is done."""
    expert = HandoverExpert(env)
    obs, info = env.reset(seed=seed)
    expert.reset(seed)
    seen = []
    for _ in range(EPISODE_STEPS["handover"]):
        obs, _, _, truncated, info = env.step(expert.act(obs, info))
        seen.append(expert.phase)
        if expert.done or truncated:
            break
    return seen


# Seeds 4 and 9: retracting straight up from the tip, the palm dragged the gauze (standing on its edge on
# the surgeon's palm) upright and it fell off the palm's side: delivered, but gone after the retract.
@pytest.mark.parametrize("seed", [4, 9])
def test_the_gauze_lies_flat_in_the_surgeons_hand_after_the_retract(handover_gauze, seed):
    env = handover_gauze
    result = run_expert_episode(env, HandoverExpert(env), seed, EPISODE_STEPS["handover"], finish=True)
    assert result.success and result.success_at_end, result
    body, _ = env.object_ids("gauze")
    gauze_normal = env.data.xmat[body].reshape(3, 3)[:, 2]
    site = env.data.site(env.scene.surgeon.palm_sites["right"])
    palm_normal = np.asarray(site.xmat).reshape(3, 3)[:, 0]
    # Flat on the palm (measured 11-13 deg: it rests against the fingertips' lip), not on its edge.
    assert abs(float(gauze_normal @ palm_normal)) > math.cos(math.radians(25.0))


def test_the_gauze_is_laid_before_the_retract(handover_gauze):
    seen = _phases(handover_gauze, 4)
    assert "lay" in seen and seen.index("lay") < seen.index("retract")
    assert seen.count("lay") <= HandoverExpert.LAY_STEPS


def test_a_syringe_is_tipped_off_without_the_lay():
    env = HandoverEnv("syringe", obs_type="state")
    try:
        seen = _phases(env, 13)
    finally:
        env.close()
    assert "retract" in seen and "lay" not in seen
