"""The place and handover experts drive PlaceEnv / HandoverEnv through their action spaces, in real
physics, from the in-hand start states (closed grasp for bottle and cup, open palm for the flat classes);
the bottle is handed lying across the surgeon's palm."""

from dataclasses import replace

import numpy as np
import pytest

from roboassist_vla.data.experts import HandoverExpert, PlaceExpert, run_expert_episode
from roboassist_vla.envs.in_hand import InHandStart, InHandStartError, start_kind
from roboassist_vla.envs.registration import EPISODE_STEPS
from roboassist_vla.envs.tasks import HandoverEnv, PlaceEnv
from roboassist_vla.sim.exceptions import ConfigError
from roboassist_vla.sim.scene.contacts import contact_partners


@pytest.fixture(scope="module")
def place_bottle():
    env = PlaceEnv("bottle", obs_type="state")
    yield env
    env.close()


@pytest.fixture(scope="module")
def handover_gauze():
    env = HandoverEnv("gauze", obs_type="state")
    yield env
    env.close()


def test_the_grasped_start_holds_the_object_in_the_closed_hand_only(place_bottle):
    env = place_bottle
    env.reset(seed=4)
    assert env.held_start.kind == "grasp" == start_kind("bottle")
    body, geoms = env.object_ids("bottle")
    partners = contact_partners(env.data, geoms)
    assert np.isin(partners, env.hand_geoms()).all() and len(partners) >= 3  # palm and fingers, nothing else
    assert env.held_start.creep < 0.02
    z0 = env.data.xpos[body, 2]
    arm = [env.pd.targets[env.pd.joint_index[j]] for j in env.layout.arm_joints()]
    hand = env.data.ctrl[[env.model.actuator(a).id for a in env.layout.hand_actuators()]]
    hold = np.concatenate([arm, hand])
    for _ in range(30):  # 1 s holding still: the grasp carries the bottle, no success
        _, _, terminated, _, info = env.step(hold)
        assert not terminated and not info["check"]["released"]
    assert abs(env.data.xpos[body, 2] - z0) < 0.01 and env.data.xpos[body, 2] > 0.85


def test_a_start_that_does_not_hold_is_refused(place_bottle):
    env = place_bottle
    start = InHandStart(env, "bottle", "right")
    start.style = replace(start.style, closed=(0.0,) * 6)  # the hand never closes
    with pytest.raises(InHandStartError, match="bottle"):
        start.apply(np.random.default_rng(0))
    with pytest.raises(ConfigError, match=r"env\.arms"):  # a two-hand class is handed with both
        HandoverEnv("aluminum_box", arms="right", obs_type="state")


@pytest.mark.parametrize("seed", [0, 1])
def test_place_from_a_closed_grasp_succeeds(place_bottle, seed):
    result = run_expert_episode(
        place_bottle, PlaceExpert(place_bottle), seed, EPISODE_STEPS["place"], finish=True
    )
    assert result.success and result.success_at_end, result
    assert result.phase in ("release", "retract", "done")


def test_handover_from_the_open_palm_succeeds_inside_the_corridor(handover_gauze):
    env = handover_gauze
    expert = HandoverExpert(env)
    result = run_expert_episode(env, expert, 0, EPISODE_STEPS["handover"])
    assert result.success, result
    assert result.check["on_surgeon_hand"] and not result.check["omega_violation"]
    assert result.steps > 60  # it waited for the surgeon's hand (extended at 2 s)


def test_a_bottle_is_handed_lying_and_stays_in_the_surgeons_hand():
    env = HandoverEnv("bottle", obs_type="state")
    try:
        result = run_expert_episode(env, HandoverExpert(env), 0, EPISODE_STEPS["handover"], finish=True)
        body, _ = env.object_ids("bottle")
        axis = env.data.xmat[body].reshape(3, 3)[:, 2]
    finally:
        env.close()
    assert result.success and result.success_at_end, result  # still in the hand after the retract
    assert abs(axis[2]) < 0.3, axis  # lying across the palm, not standing


def test_same_seed_same_actions_and_seeds_differ(handover_gauze):
    env = handover_gauze

    def actions(seed, steps=25):
        obs, info = env.reset(seed=seed)
        expert = HandoverExpert(env)
        expert.reset(seed)
        out = []
        for _ in range(steps):
            a = expert.act(obs, info)
            assert env.action_space.contains(a)
            obs, _, _, _, info = env.step(a)
            out.append(a)
        return np.array(out)

    a0 = actions(3)
    np.testing.assert_array_equal(a0, actions(3))
    assert not np.array_equal(a0, actions(4))
