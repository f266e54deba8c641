"""Stage-wise training on a tiny real corpus: stages, resume, weights lineage, multi-process agreement."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import torch
from safetensors.torch import load_file

from roboassist_vla.training.export import tensor_digest
from roboassist_vla.training.run import run
from roboassist_vla.training.stages import load_backbone_state

REPO = Path(__file__).resolve().parents[2]


def test_stage_two_starts_from_stage_one_backbone_and_keeps_its_encoders(tiny_run):
    stage1 = load_backbone_state(tiny_run)
    for name in ("grasp_bottle", "grasp_aluminum_box"):
        ckpt = tiny_run.output_dir / "experts" / name
        exported = load_file(ckpt / "model.safetensors")
        card = json.loads((ckpt / "card.json").read_text())
        enc = [k for k in exported if k.startswith("backbone.encoders.")]
        assert enc, "the export has camera encoders"
        # fp16 export: the frozen encoders are stage 1's weights, rounded once to half precision.
        assert all(torch.equal(exported[k], stage1[k].half()) for k in enc)
        assert card["stage1_sha256"] == tensor_digest(stage1, "backbone.encoders.")
        # ... while the trunk was fine-tuned away from stage 1.
        assert not torch.equal(exported["backbone.fuse.0.weight"], stage1["backbone.fuse.0.weight"].half())
        assert card["dataset"] == f"roboassist/{name}" and card["episodes_train"] + card["episodes_val"] == 3


def test_stage_one_resumes_from_its_checkpoint(tiny_corpus, tmp_path, make_tiny_config):
    tiny_config = make_tiny_config
    cfg = tiny_config(tiny_corpus, tmp_path, stage="backbone")
    cfg.backbone.stop_after = 3  # an interrupted run: 3 of its 6 steps
    run(cfg)
    assert torch.load(tmp_path / "backbone" / "last.pt", weights_only=False)["step"] == 3
    resumed = tiny_config(tiny_corpus, tmp_path, stage="backbone", resume=True)
    run(resumed)
    assert torch.load(tmp_path / "backbone" / "last.pt", weights_only=False)["step"] == 6
    # Same 6 steps in one go: resuming changes nothing (same per-step seeds, optimizer state restored).
    straight = tiny_config(tiny_corpus, tmp_path / "straight", stage="backbone")
    run(straight)
    a = torch.load(tmp_path / "backbone" / "last.pt", weights_only=False)["model"]
    b = torch.load(tmp_path / "straight" / "backbone" / "last.pt", weights_only=False)["model"]
    assert all(torch.allclose(a[k], b[k], atol=1e-6) for k in a)


def _train_cli(args: list[str], out: Path, processes: int) -> dict:
    launcher = [
        sys.executable,
        "-m",
        "accelerate.commands.launch",
        "--cpu",
        f"--num_processes={processes}",
        "--num_machines=1",
        "--mixed_precision=no",
        "--dynamo_backend=no",
    ]
    env = {**os.environ, "OMP_NUM_THREADS": "1", "PYTHONPATH": str(REPO)}
    subprocess.run(
        [*launcher, str(REPO / "train.py"), *args, f"--output_dir={out}"],
        check=True,
        env=env,
        capture_output=True,
        timeout=600,
    )
    return json.loads((out / "summary.json").read_text())


def test_two_process_accelerate_run_agrees_with_one_process(tiny_corpus, tmp_path):
    args = [
        f"--corpus={tiny_corpus}",
        "--experts=[grasp_bottle]",
        "--stage=backbone",
        "--backbone.steps=4",
        "--backbone.batch_size=8",
        "--validation_episodes=1",
        "--policy.image_size=32",
        "--policy.conv_channels=[8,8]",
        "--policy.keypoints=4",
        "--policy.trunk_dim=32",
        "--policy.head_hidden=32",
        "--policy.chunk_size=5",
        "--policy.n_action_steps=5",
        "--policy.dropout=0",
        "--policy.shift_pixels=0",
    ]
    one = _train_cli(args, tmp_path / "one", 1)
    two = _train_cli(args, tmp_path / "two", 2)
    v1, v2 = one["stage1"]["val_loss"], two["stage1"]["val_loss"]
    assert abs(v1 - v2) <= 0.02 * abs(v1), (v1, v2)


def test_tuned_stage_two_fine_tunes_the_encoders_from_stage_one(tiny_run, make_tiny_config, tmp_path):
    cfg = make_tiny_config(tiny_run.corpus, tmp_path, stage="experts", stage2_encoders="tuned", fp16=False)
    cfg.experts = ["grasp_bottle"]
    (tmp_path / "backbone").mkdir()
    (tmp_path / "backbone" / "last.pt").write_bytes(
        (tiny_run.output_dir / "backbone" / "last.pt").read_bytes()
    )
    card = run(cfg)["grasp_bottle"]
    stage1 = load_backbone_state(tiny_run)
    exported = load_file(tmp_path / "experts" / "grasp_bottle" / "model.safetensors")
    assert card["stage1_sha256"] == tensor_digest(stage1, "backbone.encoders.")
    changed = [
        k for k in exported if k.startswith("backbone.encoders.") and not torch.equal(exported[k], stage1[k])
    ]
    assert changed, "tuned stage 2 trains the camera encoders"
