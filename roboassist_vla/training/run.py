"""``train.py``'s job: stage 1, stage 2 for every expert, export, and a summary of what it cost."""

from __future__ import annotations

import json
import logging

from roboassist_vla.policies.experts import EXPERTS
from roboassist_vla.training.config import TrainConfig
from roboassist_vla.training.export import command_line, export_expert, git_revision, tensor_digest
from roboassist_vla.training.stages import (
    StageResult,
    load_backbone_state,
    load_corpus,
    make_accelerator,
    split_episodes,
    train_backbone,
    train_expert,
)

log = logging.getLogger(__name__)


def _describe(r: StageResult, steps: int, batch: int) -> str:
    val = "n/a" if r.val_loss is None else f"{r.val_loss:.4f}"
    cost = f"{r.cpu_s / 60:.1f} CPU-min ({r.wall_s / 60:.1f} min wall) this run"
    return f"{steps} steps x batch {batch}, {cost}, train L1 {r.train_loss:.4f}, validation L1 {val}"


def run(cfg: TrainConfig) -> dict[str, dict]:
    """Train what ``cfg.stage`` asks; returns {expert: its card} for the experts exported now."""
    acc = make_accelerator()
    datasets = load_corpus(cfg)
    summary_path = cfg.output_dir / "summary.json"
    summary = json.loads(summary_path.read_text()) if summary_path.exists() else {}
    if cfg.stage in ("backbone", "all"):
        result = train_backbone(cfg, datasets, acc)
        summary["stage1"] = {
            "experts": list(datasets),
            "description": _describe(result, cfg.backbone.steps, cfg.backbone.batch_size),
            "cpu_s": result.cpu_s,
            "wall_s": result.wall_s,
            "val_loss": result.val_loss,
        }
    cards: dict[str, dict] = {}
    if cfg.stage in ("experts", "all"):
        corpus_state = load_backbone_state(cfg)
        stage1 = summary.get("stage1", {}).get("description", "see the stage-1 run's summary.json")
        for name, ds in datasets.items():
            out_dir = cfg.output_dir / "experts" / name
            if cfg.resume and (out_dir / "card.json").exists():
                log.info("%s: already exported, skipped (resume)", name)
                continue
            policy, result = train_expert(cfg, name, ds, corpus_state, acc)
            train_eps, val_eps = split_episodes(ds, cfg.validation_episodes, cfg.seed)
            card = {
                "expert": name,
                "dataset": EXPERTS[name].repo_id,
                "corpus": str(cfg.corpus),
                "episodes_train": len(train_eps),
                "episodes_val": len(val_eps),
                "frames_train": int(sum(ds.episode_starts[e + 1] - ds.episode_starts[e] for e in train_eps)),
                "seed_range": f"{int(ds.episode_seeds.min())}..{int(ds.episode_seeds.max())}",
                "train_seed": cfg.seed,
                "stage1": stage1,
                "stage2": _describe(result, cfg.expert.steps, cfg.expert.batch_size),
                "stage2_cpu_s": result.cpu_s,
                "stage2_val_loss": result.val_loss,
                "stage1_sha256": tensor_digest(corpus_state, "backbone.encoders."),
                "command": command_line(),
                "git_revision": git_revision(),
                "chunk_size": cfg.policy.chunk_size,
                "n_action_steps": cfg.policy.n_action_steps,
            }
            if acc.is_main_process:
                export_expert(policy, ds, out_dir, card, cfg.fp16)
            cards[name] = card
            summary.setdefault("experts", {})[name] = {
                k: card[k] for k in ("stage2", "stage2_cpu_s", "stage2_val_loss")
            }
    if acc.is_main_process:
        summary_path.parent.mkdir(parents=True, exist_ok=True)
        summary_path.write_text(json.dumps(summary, indent=2) + "\n")
    return cards
