"""Writing a trained expert as a LeRobot checkpoint folder with its model card.

``<dir>/config.json``, ``model.safetensors`` (float16 when asked: loading casts back to the
model's float32), the pre/post-processor files with the expert's normalisation statistics, and
``README.md`` + ``card.json``: datasets and episode counts, seeds, the command, the git revision, the
stage-1 weights it started from (sha256) and the measured losses and costs.
"""

from __future__ import annotations

import hashlib
import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import torch

from roboassist_vla.policies.roboassist_expert.modeling_roboassist_expert import RoboAssistExpertPolicy
from roboassist_vla.policies.roboassist_expert.processor_roboassist_expert import (
    make_roboassist_expert_pre_post_processors,
)
from roboassist_vla.training.chunks import normalization_stats
from roboassist_vla.training.frame_cache import DecodedDataset


def tensor_digest(state: dict[str, torch.Tensor], prefix: str = "") -> str:
    """sha256 over the float32 bytes of the tensors whose key starts with ``prefix`` (sorted by key)."""
    h = hashlib.sha256()
    for k in sorted(state):
        if k.startswith(prefix):
            h.update(k.encode())
            h.update(state[k].detach().to(torch.float32).contiguous().numpy().tobytes())
    return h.hexdigest()


def git_revision() -> str:
    try:
        out = subprocess.run(
            ["git", "rev-parse", "HEAD"],
            capture_output=True,
            text=True,
            check=True,
            cwd=Path(__file__).resolve().parent,
        )
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            capture_output=True,
            text=True,
            cwd=Path(__file__).resolve().parent,
        ).stdout.strip()
        return out.stdout.strip() + ("+dirty" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def export_expert(
    policy: RoboAssistExpertPolicy, ds: DecodedDataset, out_dir: Path, card: dict[str, Any], fp16: bool
) -> Path:
    """Write ``policy`` (+ processors and card) to ``out_dir``; returns it."""
    out_dir.mkdir(parents=True, exist_ok=True)
    state = {
        k: (v.half() if fp16 and v.is_floating_point() else v).contiguous()
        for k, v in policy.state_dict().items()
    }
    policy.save_pretrained(out_dir, state_dict=state)
    stats = {k: {s: torch.as_tensor(v) for s, v in d.items()} for k, d in normalization_stats(ds).items()}
    pre, post = make_roboassist_expert_pre_post_processors(policy.config, dataset_stats=stats)
    pre.save_pretrained(out_dir)
    post.save_pretrained(out_dir)
    card = {
        **card,
        "weights_dtype": "float16" if fp16 else "float32",
        "parameters": sum(p.numel() for p in policy.parameters()),
    }
    (out_dir / "card.json").write_text(json.dumps(card, indent=2, sort_keys=True) + "\n")
    (out_dir / "README.md").write_text(model_card_markdown(card))
    return out_dir


def model_card_markdown(card: dict[str, Any]) -> str:
    lines = [
        f"# RoboAssist action expert `{card['expert']}`",
        "",
        "A `roboassist_expert` LeRobot policy: the shared backbone (camera encoders with spatial soft-argmax",
        "keypoints, proprioception, an expert-conditioned trunk) and this expert's action-chunk head.",
        "",
        f"- dataset: `{card['dataset']}` — {card['episodes_train']} training episodes "
        f"({card['frames_train']} frames), {card['episodes_val']} held out for validation; "
        f"episode seeds {card['seed_range']}",
        f"- stage 1 (shared backbone): {card['stage1']}",
        f"- stage 2 (this expert, encoders frozen): {card['stage2']}",
        f"- started from stage-1 weights sha256 `{card['stage1_sha256'][:16]}…`",
        f"- parameters: {card['parameters']}, stored as {card['weights_dtype']}",
        f"- git revision: `{card['git_revision']}`",
        "",
        "Reproduce:",
        "",
        "```bash",
        card["command"],
        "```",
        "",
    ]
    if card.get("closed_loop"):
        lines += ["Closed-loop evaluation:", "", f"{card['closed_loop']}", ""]
    return "\n".join(lines)


def command_line() -> str:
    return " ".join(["python", *[a if " " not in a else repr(a) for a in sys.argv]])
