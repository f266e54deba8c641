"""The two-hand handover of the aluminium box and the surgical drape: BimanualHandoverExpert hands each
class into the surgeon's two hands in real physics (state-only envs), and the collection path records
it into its own 26-number LeRobot dataset."""

import math

import pytest
from lerobot.datasets.lerobot_dataset import LeRobotDataset

from roboassist_vla.data.collection import RecordConfig, expert_class, record, repo_id, skill_layout
from roboassist_vla.data.experts import HandoverExpert, run_expert_episode
from roboassist_vla.data.experts.bimanual_handover import BimanualHandoverExpert, handover_expert
from roboassist_vla.envs.layout import ActionLayout
from roboassist_vla.envs.registration import EPISODE_STEPS
from roboassist_vla.envs.tasks import HandoverEnv

BOX = "aluminum_box"
DRAPE = "surgical_drape"
# Seeds of the 50-seed benchmark (bench/place_handover.py) that succeed earliest (box step 167, drape 218).
SEEDS = {BOX: 40, DRAPE: 49}


def test_the_handover_expert_and_dataset_follow_the_class():
    for name in (BOX, DRAPE):
        cfg = RecordConfig(skill="handover", object=name)
        assert skill_layout(cfg).arms == "both" and len(skill_layout(cfg).action_names()) == 26
    assert repo_id("handover", BOX) == repo_id("handover", DRAPE) == "roboassist/handover_two_hand"
    assert repo_id("handover", "gauze") == repo_id("handover", None) == "roboassist/handover"
    assert skill_layout(RecordConfig(skill="handover", object="gauze")).arms == "right"
    assert expert_class("handover") is handover_expert


@pytest.mark.parametrize("name", [BOX, DRAPE])
def test_the_expert_hands_the_object_into_both_hands_and_retracts(name):
    env = HandoverEnv(name, obs_type="state")
    try:
        expert = handover_expert(env)
        assert isinstance(expert, BimanualHandoverExpert)
        result = run_expert_episode(env, expert, SEEDS[name], EPISODE_STEPS["handover"], finish=True)
        # On both of the surgeon's hands, let go, the palms retracted, inside the corridor: when it
        # first held and again once the expert had finished.
        assert result.success and result.success_at_end, result
        check = result.check
        assert check["on_both_hands"] and check["retracted"] and not check["omega_violation"], check
        assert result.phase in ("withdraw", "retract", "done")  # the box's palms clear it withdrawn
        assert result.steps > 60  # it waited for the surgeon's hands (held out at 2 s)
    finally:
        env.close()


def test_a_one_hand_class_keeps_the_one_hand_expert():
    env = HandoverEnv("gauze", obs_type="state")
    try:
        assert type(handover_expert(env)) is HandoverExpert and env.receiving_hands == 1
    finally:
        env.close()


def test_record_writes_a_26_number_handover_dataset(tmp_path):
    # A short, cut-off episode (kept as a failure): the layout and the writer are what is tested here.
    cfg = RecordConfig(skill="handover", object=BOX, episodes=1, seed=SEEDS[BOX], cameras=["head"],
                       width=32, height=32, max_steps=20, keep_failures=True, root=tmp_path,
                       progress=False)  # fmt: skip
    summary = record(cfg)
    assert summary.saved == 1, summary.line()
    rid = repo_id("handover", BOX)
    dataset = LeRobotDataset(rid, root=tmp_path / rid)
    assert dataset.num_frames == 20
    frame = dataset[0]
    assert frame["action"].shape == (26,) and frame["observation.state"].shape == (26,)
    assert frame["observation.images.head"].shape == (3, 32, 32)
    assert dataset.meta.features["action"]["names"] == list(ActionLayout("both").action_features())
    assert math.isclose(dataset.fps, 30)
