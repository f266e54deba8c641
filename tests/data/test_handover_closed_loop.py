"""The handover expert is closed-loop on the surgeon's live palm, in real physics: it never goes in
toward a palm that is not offered, lets go only over an offered palm, and resumes a handover that was
held back from outside (as L2 does) from wherever the hand was left, not from a timed script."""

from typing import Any

import numpy as np
import pytest

from roboassist_vla.data.experts import HandoverExpert
from roboassist_vla.envs.registration import EPISODE_STEPS
from roboassist_vla.envs.tasks import HandoverEnv
from roboassist_vla.sim.scene.surgeon import handover_script


class _SurgeonKeepsWorking(HandoverEnv):
    """The surgeon never turns to receive: the right hand stays at the operating table."""

    def _surgeon_script(self, sample: Any, rng: np.random.Generator) -> Any:
        turn = self.scene.config.surgeon.handover_turn
        return handover_script(turn, start=1e5, base=sample.surgeon_working)


def test_a_palm_that_is_never_offered_is_never_approached():
    env = _SurgeonKeepsWorking("bottle", obs_type="state")
    try:
        expert = HandoverExpert(env)
        obs, info = env.reset(seed=0)
        expert.reset(0)
        start = expert.palm().translation()
        for _ in range(120):  # 4 s, twice the surgeon's usual turn and reach
            obs, _, _, _, info = env.step(expert.act(obs, info))
            assert expert.phase in ("approach", "wait") and not expert.tracker.offered
            assert expert._opening == 0.0 and not info["check"]["released"]
        # It holds back in the carry pose until a palm is first offered (no standoff to go to yet).
        assert expert.phase == "approach" and expert.holding_back
        assert float(np.linalg.norm(expert.palm().translation() - start)) < 0.02
    finally:
        env.close()


def _run(env: HandoverEnv, seed: int, pause_in: str | None, pause_ticks: int = 30) -> dict[str, Any]:
    """One episode; with ``pause_in``, the expert is not stepped for ``pause_ticks`` once that phase has
    run 5 steps, while the arm is driven back to where it was 15 steps earlier (an avoidance)."""
    expert = HandoverExpert(env)
    obs, info = env.reset(seed=seed)
    expert.reset(seed)
    side = env.layout.primary_side
    actions: list[np.ndarray] = []
    released_while_not_offered, paused, success = 0, False, False
    for _ in range(EPISODE_STEPS["handover"] + pause_ticks):
        if pause_in and not paused and expert.phase == pause_in and expert.steps_in_phase >= 5:
            paused = True
            back = actions[-15].copy()
            for _ in range(pause_ticks):
                obs, _, terminated, _, info = env.step(back)
            # As the supervised runtime does on resumption: the palm reference restarts where it is.
            expert.arm.commanded[side] = expert.arm.palm_in_world(env.data.qpos, side)
        opening = expert._opening
        action = expert.act(obs, info)
        actions.append(action)
        if expert.phase == "release" and expert._opening > opening and not expert.tracker.offered:
            released_while_not_offered += 1
        obs, _, terminated, _, info = env.step(action)
        if terminated:
            success = True
            break
    return {"success": success, "paused": paused, "bad_release": released_while_not_offered, "check": info}


@pytest.mark.parametrize(("cls", "pause_in"), [("bottle", "over"), ("syringe", "present")])
def test_a_handover_held_back_from_outside_resumes_from_where_the_hand_is(cls, pause_in):
    env = HandoverEnv(cls, obs_type="state")
    try:
        out = _run(env, seed=1, pause_in=pause_in)
    finally:
        env.close()
    assert out["paused"], "the pause never happened: the phase was not reached"
    assert out["success"], out["check"].get("check")
    assert out["bad_release"] == 0
