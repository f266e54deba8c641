"""The two training stages.

Stage 1 (``backbone``): the shared backbone and one head per expert, trained together on the whole
corpus; each step takes one expert's batch (experts drawn in proportion to the square root of their
frame counts, so small datasets are not drowned). Frames are augmented by random shifts.

Stage 2 (``experts``): each expert starts from stage 1's backbone and its own head; its camera
encoders are frozen, so their output is computed once per frame (``feature_views`` shifted views)
and cached; trunk and head are fine-tuned on the cache. This is what makes an expert cheap: the
encoders are ~90% of a step's cost and stage 2 never runs them backwards.

Both stages run under ``accelerate`` (one process, or ``accelerate launch`` for several: every
process draws the same global batch from the step's seed and trains on its share, so the loss does
not depend on the process count).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import torch
from accelerate import Accelerator, DistributedDataParallelKwargs
from tqdm import tqdm

from roboassist_vla.policies.experts import EXPERTS
from roboassist_vla.policies.roboassist_expert.modeling_roboassist_expert import (
    CAMERA_FEATURES,
    RoboAssistExpertPolicy,
)
from roboassist_vla.training.chunks import ChunkSampler
from roboassist_vla.training.config import StageConfig, TrainConfig
from roboassist_vla.training.corpus_model import CorpusModel, expert_config, expert_state_dict
from roboassist_vla.training.frame_cache import DecodedDataset, load_decoded


@dataclass
class StageResult:
    """What a stage measured: steps run now, CPU seconds of this process, wall seconds, final losses."""

    steps: int
    cpu_s: float
    wall_s: float
    train_loss: float
    val_loss: float | None


def lr_at(step: int, stage: StageConfig) -> float:
    """2% linear warm-up, then cosine decay to 10% of the peak."""
    warm = max(1, stage.steps // 50)
    if step < warm:
        return stage.lr * (step + 1) / warm
    t = (step - warm) / max(1, stage.steps - warm)
    return stage.lr * (0.1 + 0.45 * (1 + math.cos(math.pi * t)))


def split_episodes(ds: DecodedDataset, n_val: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """(train, validation) episode indices; validation is empty when the dataset is too small."""
    order = np.random.default_rng([seed, ds.n_episodes]).permutation(ds.n_episodes)
    n_val = n_val if ds.n_episodes > 2 * n_val else 0
    return np.sort(order[n_val:]), np.sort(order[:n_val])


def validation_batch(ds: DecodedDataset, chunk_size: int, episodes: np.ndarray) -> dict | None:
    """About 256 evenly spaced frames of the validation ``episodes`` (None without a split)."""
    if len(episodes) == 0:
        return None
    sampler = ChunkSampler(ds, chunk_size, episodes)
    return sampler.batch(sampler.frame_ids[:: max(1, len(sampler) // 256)])


def load_corpus(cfg: TrainConfig) -> dict[str, DecodedDataset]:
    return {
        n: load_decoded(cfg.corpus, EXPERTS[n].repo_id, cfg.output_dir / "frame_cache")
        for n in cfg.available_experts()
    }


def _save_atomic(obj: dict, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    torch.save(obj, tmp)
    tmp.replace(path)


def _global_batch(rng: np.random.Generator, frames: np.ndarray, size: int, acc: Accelerator) -> np.ndarray:
    """The step's global batch (same on every process), and this process' share of it."""
    idx = rng.choice(frames, size=size, replace=len(frames) < size)
    return idx[acc.process_index :: acc.num_processes]


def train_backbone(cfg: TrainConfig, datasets: dict[str, DecodedDataset], acc: Accelerator) -> StageResult:
    """Stage 1; checkpoints to ``output_dir/backbone/last.pt`` and resumes from it."""
    torch.manual_seed(cfg.seed)
    model = CorpusModel(cfg.policy, datasets)
    opt = torch.optim.AdamW(
        model.parameters(), lr=cfg.backbone.lr, weight_decay=cfg.policy.optimizer_weight_decay
    )
    ckpt_path = cfg.output_dir / "backbone" / "last.pt"
    start = 0
    if cfg.resume and ckpt_path.exists():
        ckpt = torch.load(ckpt_path, map_location="cpu", weights_only=False)
        model.load_state_dict(ckpt["model"])
        opt.load_state_dict(ckpt["optimizer"])
        start = int(ckpt["step"])
    model, opt = acc.prepare(model, opt)
    names = list(datasets)
    splits = {n: split_episodes(ds, cfg.validation_episodes, cfg.seed) for n, ds in datasets.items()}
    samplers = {n: ChunkSampler(ds, cfg.policy.chunk_size, splits[n][0]) for n, ds in datasets.items()}
    weights = np.sqrt([len(samplers[n]) for n in names])
    weights /= weights.sum()
    cpu0, wall0, loss_ema = time.process_time(), time.perf_counter(), float("nan")
    bar = tqdm(
        range(start, cfg.backbone.steps),
        desc="stage 1: backbone",
        initial=start,
        total=cfg.backbone.steps,
        disable=not acc.is_main_process,
    )
    step = start - 1
    for step in bar:
        rng = np.random.default_rng([cfg.seed, 1, step])
        name = names[rng.choice(len(names), p=weights)]
        idx = _global_batch(rng, samplers[name].frame_ids, cfg.backbone.batch_size, acc)
        step_seed = hash((cfg.seed, step, acc.process_index)) & 0xFFFFFFFF
        gen = torch.Generator().manual_seed(step_seed)
        torch.manual_seed(step_seed)  # dropout: a function of the step, so resuming changes nothing
        for g in opt.param_groups:
            g["lr"] = lr_at(step, cfg.backbone)
        loss = model(name, samplers[name].batch(idx), gen)
        opt.zero_grad(set_to_none=True)
        acc.backward(loss)
        opt.step()
        loss_ema = loss.item() if math.isnan(loss_ema) else 0.98 * loss_ema + 0.02 * loss.item()
        bar.set_postfix(loss=f"{loss_ema:.4f}", expert=name)
        last = step + 1 == cfg.backbone.steps or step + 1 - start == cfg.backbone.stop_after
        if acc.is_main_process and ((step + 1) % cfg.backbone.save_every == 0 or last):
            state = acc.unwrap_model(model).state_dict()
            _save_atomic({"model": state, "optimizer": opt.state_dict(), "step": step + 1}, ckpt_path)
        acc.wait_for_everyone()
        if last:
            break
    val = _validation_loss(acc.unwrap_model(model), datasets, splits, cfg)
    return StageResult(
        step + 1 - start, time.process_time() - cpu0, time.perf_counter() - wall0, loss_ema, val
    )


@torch.no_grad()
def _validation_loss(model: CorpusModel, datasets, splits, cfg: TrainConfig) -> float | None:
    model.eval()
    losses = []
    for n, ds in datasets.items():
        batch = validation_batch(ds, cfg.policy.chunk_size, splits[n][1])
        if batch is not None:
            losses.append(float(model(n, batch)))
    model.train()
    return float(np.mean(losses)) if losses else None


def load_backbone_state(cfg: TrainConfig) -> dict[str, torch.Tensor]:
    path = cfg.output_dir / "backbone" / "last.pt"
    return torch.load(path, map_location="cpu", weights_only=False)["model"]


@torch.no_grad()
def cache_camera_features(
    policy: RoboAssistExpertPolicy, sampler: ChunkSampler, views: int, seed: int
) -> torch.Tensor:
    """``[views, N, F]`` camera features of every frame of the dataset; view 0 unshifted."""
    policy.eval()
    torch.manual_seed(seed)
    n = sampler.ds.n_frames
    out = None
    for v in range(views):
        for a in range(0, n, 512):
            idx = np.arange(a, min(n, a + 512))
            f = policy.camera_features(sampler.frames(idx), augment=v > 0)
            if out is None:
                out = torch.empty(views, n, f.shape[1])
            out[v, idx] = f
    return out


def train_expert(
    cfg: TrainConfig, name: str, ds: DecodedDataset, corpus_state: dict, acc: Accelerator
) -> tuple[RoboAssistExpertPolicy, StageResult]:
    """Stage 2 for one expert from stage 1's weights: with ``stage2_encoders="frozen"`` the camera
    encoders are fixed and trunk + head train on cached features; ``"tuned"`` fine-tunes everything
    on the frames (random shifts), at the cost of running the encoders every step."""
    torch.manual_seed(cfg.seed)
    frozen = cfg.stage2_encoders == "frozen"
    policy = RoboAssistExpertPolicy(replace(expert_config(cfg.policy, ds, name), freeze_encoder=frozen))
    policy.load_state_dict(expert_state_dict(corpus_state, name), strict=True)
    train_eps, val_eps = split_episodes(ds, cfg.validation_episodes, cfg.seed)
    sampler = ChunkSampler(ds, cfg.policy.chunk_size, train_eps)
    cpu0, wall0 = time.process_time(), time.perf_counter()
    features = cache_camera_features(policy, sampler, cfg.feature_views, cfg.seed) if frozen else None
    policy.train()
    opt = torch.optim.AdamW(
        policy.get_optim_params(), lr=cfg.expert.lr, weight_decay=cfg.policy.optimizer_weight_decay
    )
    model, opt = acc.prepare(policy, opt)
    loss_ema = float("nan")
    bar = tqdm(range(cfg.expert.steps), desc=f"stage 2: {name}", disable=not acc.is_main_process)
    for step in bar:
        rng = np.random.default_rng([cfg.seed, 2, step])
        idx = _global_batch(rng, sampler.frame_ids, cfg.expert.batch_size, acc)
        torch.manual_seed(hash((cfg.seed, 2, step, acc.process_index)) & 0xFFFFFFFF)
        for g in opt.param_groups:
            g["lr"] = lr_at(step, cfg.expert)
        if features is not None:
            views = torch.from_numpy(rng.integers(0, cfg.feature_views, size=len(idx)))
            batch = {CAMERA_FEATURES: features[views, torch.from_numpy(idx)], **sampler.targets(idx)}
        else:
            batch = sampler.batch(idx)
        loss, _ = model(batch)
        opt.zero_grad(set_to_none=True)
        acc.backward(loss)
        opt.step()
        loss_ema = loss.item() if math.isnan(loss_ema) else 0.98 * loss_ema + 0.02 * loss.item()
        bar.set_postfix(loss=f"{loss_ema:.4f}")
    policy = acc.unwrap_model(model)
    policy.eval()
    batch = validation_batch(ds, cfg.policy.chunk_size, val_eps)
    with torch.no_grad():
        val = None if batch is None else float(policy.forward(batch)[0])
    return policy, StageResult(
        cfg.expert.steps, time.process_time() - cpu0, time.perf_counter() - wall0, loss_ema, val
    )


def make_accelerator() -> Accelerator:
    # Stage 1 routes each step to one head: the others get no gradient, which DDP must be told.
    return Accelerator(kwargs_handlers=[DistributedDataParallelKwargs(find_unused_parameters=True)])
