"""``train.py`` configuration (draccus: every field is a ``--a.b=c`` flag; presets in configs/train/)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from roboassist_vla.paths import outputs_root
from roboassist_vla.policies.errors import PolicyConfigError
from roboassist_vla.policies.experts import EXPERTS
from roboassist_vla.policies.roboassist_expert.configuration_roboassist_expert import RoboAssistExpertConfig

STAGES = ("backbone", "experts", "all")


@dataclass
class StageConfig:
    """One training stage's optimisation.

    Attributes:
        steps: optimiser steps (stage 2: per expert).
        batch_size: samples per step, over all processes together.
        lr: peak learning rate (cosine decay to 10% over ``steps``, 2% linear warm-up).
        save_every: checkpoint period, steps (the last step always saves).
        stop_after: end this run after so many steps, checkpointed (continue with ``--resume=true``):
            a long stage trained in time-boxed slices follows the same schedule as one run.
    """

    steps: int = 2000
    batch_size: int = 64
    lr: float = 1e-3
    save_every: int = 250
    stop_after: int | None = None


@dataclass
class ExpertStageConfig(StageConfig):
    """Stage 2's defaults: many cheap steps on cached features, larger batches, a lower rate."""

    steps: int = 1500
    batch_size: int = 256
    lr: float = 3e-4


@dataclass
class TrainConfig:
    """Stage-wise training of the action experts.

    Attributes:
        corpus: collection root holding ``roboassist/<expert dataset>`` (``roboassist build-corpus``).
        experts: experts to train (default: every expert whose dataset is in the corpus).
        stage: ``backbone`` (stage 1: the shared backbone and all heads on the whole corpus),
            ``experts`` (stage 2: each expert fine-tuned from stage 1, encoders frozen, on cached
            camera features) or ``all`` (both).
        output_dir: where checkpoints, caches and model cards go.
        resume: continue an interrupted run from its last checkpoint.
        seed: seeds sampling, augmentation and initialisation.
        stage2_encoders: ``frozen`` (stage 2 trains trunk and head on cached camera features) or
            ``tuned`` (stage 2 fine-tunes the encoders too, on frames: costlier per step).
        feature_views: stage 2 caches this many randomly shifted views of every frame (augmentation
            without running the encoders again).
        validation_episodes: episodes per dataset held out of training for the validation loss.
        fp16: ship the exported experts' weights in float16.
        policy: the backbone's architecture and the experts' chunking (``--policy.*``).
    """

    corpus: Path = field(default_factory=lambda: outputs_root() / "datasets" / "experts")
    experts: list[str] | None = None
    stage: str = "all"
    output_dir: Path = field(default_factory=lambda: outputs_root() / "train" / "experts")
    resume: bool = False
    seed: int = 0
    backbone: StageConfig = field(default_factory=StageConfig)
    expert: ExpertStageConfig = field(default_factory=ExpertStageConfig)
    stage2_encoders: str = "frozen"
    feature_views: int = 4
    validation_episodes: int = 4
    fp16: bool = True
    policy: RoboAssistExpertConfig = field(default_factory=lambda: RoboAssistExpertConfig(device="cpu"))

    def __post_init__(self) -> None:
        if self.stage not in STAGES:
            raise PolicyConfigError("stage", self.stage, f"one of {list(STAGES)}")
        for name in self.experts or ():
            if name not in EXPERTS:
                raise PolicyConfigError("experts", name, f"names of {list(EXPERTS)}")
        for prefix, s in (("backbone", self.backbone), ("expert", self.expert)):
            if s.steps < 1 or s.batch_size < 1 or not s.lr > 0:
                raise PolicyConfigError(
                    f"{prefix}.steps/batch_size/lr", (s.steps, s.batch_size, s.lr), "positive"
                )
        if self.stage2_encoders not in ("frozen", "tuned"):
            raise PolicyConfigError("stage2_encoders", self.stage2_encoders, "'frozen' or 'tuned'")
        if self.feature_views < 1:
            raise PolicyConfigError("feature_views", self.feature_views, ">= 1")

    def available_experts(self) -> list[str]:
        """The requested experts (or all), each checked to have its dataset in the corpus."""
        names = self.experts or [
            n for n, s in EXPERTS.items() if (self.corpus / s.repo_id / "meta/info.json").exists()
        ]
        missing = [n for n in names if not (self.corpus / EXPERTS[n].repo_id / "meta/info.json").exists()]
        if missing:
            raise PolicyConfigError(
                "corpus", str(self.corpus), f"datasets for {missing} (roboassist build-corpus)"
            )
        if not names:
            raise PolicyConfigError("corpus", str(self.corpus), "at least one expert dataset")
        return names
