"""The expert policy as a LeRobot plugin: factory lookup, save/load, checkpoints, inference."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest
import torch
from lerobot.configs import PreTrainedConfig
from lerobot.policies.factory import get_policy_class, make_policy_config

from roboassist_vla.policies.errors import CheckpointError, PolicyConfigError
from roboassist_vla.policies.expert_skill import LearnedExpert, shipped_checkpoint
from roboassist_vla.policies.experts import EXPERTS
from roboassist_vla.policies.roboassist_expert.modeling_roboassist_expert import RoboAssistExpertPolicy


def test_lerobot_factory_finds_the_plugin_by_its_type_name():
    assert get_policy_class("roboassist_expert") is RoboAssistExpertPolicy
    cfg = make_policy_config("roboassist_expert", chunk_size=8, n_action_steps=4)
    assert cfg.type == "roboassist_expert" and cfg.chunk_size == 8


def test_bad_fields_are_one_line_errors_naming_them():
    with pytest.raises(PolicyConfigError, match=r"policy.n_action_steps=30"):
        make_policy_config("roboassist_expert", chunk_size=20, n_action_steps=30)
    with pytest.raises(PolicyConfigError, match=r"policy.expert='grasp_teapot'"):
        make_policy_config("roboassist_expert", expert="grasp_teapot")


def test_save_load_round_trips_bit_exact(tiny_run, tmp_path):
    ckpt = tiny_run.output_dir / "experts" / "grasp_bottle"
    cfg = PreTrainedConfig.from_pretrained(ckpt)
    a = RoboAssistExpertPolicy.from_pretrained(ckpt, config=cfg, strict=True)
    a.save_pretrained(tmp_path / "again")
    b = RoboAssistExpertPolicy.from_pretrained(tmp_path / "again", config=cfg, strict=True)
    sa, sb = a.state_dict(), b.state_dict()
    assert sa.keys() == sb.keys()
    assert all(torch.equal(sa[k], sb[k]) for k in sa)
    batch = {
        k: torch.rand(2, *f.shape, generator=torch.Generator().manual_seed(1))
        for k, f in cfg.input_features.items()
    }
    assert torch.equal(a.predict_action_chunk(batch), b.predict_action_chunk(batch))


def _obs(expert: LearnedExpert, seed: int = 0) -> dict:
    rng = np.random.default_rng(seed)
    size = expert.config.image_features[expert.config.camera_keys[0]].shape[-1]
    state_dim = expert.config.robot_state_feature.shape[0]
    return {
        "pixels": {c: rng.integers(0, 255, (size, size, 3), dtype=np.uint8) for c in expert.cameras},
        "agent_pos": rng.normal(size=state_dim).astype(np.float32),
    }


def test_learned_expert_acts_in_the_env_layout_and_is_seeded(tiny_run):
    expert = LearnedExpert(tiny_run.output_dir / "experts" / "grasp_aluminum_box")
    expert.reset(3)
    first = [expert.act(_obs(expert, i), {}) for i in range(7)]
    expert.reset(3)
    again = [expert.act(_obs(expert, i), {}) for i in range(7)]
    assert first[0].shape == (26,) and all(np.isfinite(a).all() for a in first)
    assert all(np.array_equal(x, y) for x, y in zip(first, again, strict=True))


@pytest.mark.parametrize("damage", ["missing_config", "truncated_weights", "garbage_weights"])
def test_a_corrupt_or_missing_checkpoint_is_one_line_naming_the_file(tiny_run, tmp_path, damage):
    ckpt = tmp_path / "ckpt"
    shutil.copytree(tiny_run.output_dir / "experts" / "grasp_bottle", ckpt)
    weights = ckpt / "model.safetensors"
    if damage == "missing_config":
        (ckpt / "config.json").unlink()
        expected = "config.json: missing"
    elif damage == "truncated_weights":
        weights.write_bytes(weights.read_bytes()[: weights.stat().st_size // 2])
        expected = "model.safetensors: unusable"
    else:
        weights.write_bytes(b"\x00" * 64)
        expected = "model.safetensors: unusable"
    with pytest.raises(CheckpointError) as err:
        LearnedExpert(ckpt)
    assert expected in str(err.value) and "\n" not in str(err.value)


@pytest.mark.parametrize("name", list(EXPERTS))
def test_every_expert_is_shipped_with_its_card_and_acts_in_its_layout(name):
    ckpt = shipped_checkpoint(name)
    assert ckpt is not None, f"{name}: no shipped checkpoint"
    card = json.loads((ckpt / "card.json").read_text())
    assert card["expert"] == name and card["dataset"] == EXPERTS[name].repo_id and card["closed_loop"]
    expert = LearnedExpert(ckpt)
    expert.reset(0)
    action = expert.act(_obs(expert), {})
    assert action.shape == (EXPERTS[name].action_dim,) and np.isfinite(action).all()
