"""A tiny real corpus (LeRobot datasets recorded by the scripted experts) and a tiny trained run."""

from __future__ import annotations

from pathlib import Path

import pytest

from roboassist_vla.data.collection import RecordConfig, record
from roboassist_vla.training.config import ExpertStageConfig, StageConfig, TrainConfig
from roboassist_vla.training.run import run

# One 13-dim and one 26-dim expert, so stage 1 shares the backbone across both head sizes.
TINY_EXPERTS = ("grasp_bottle", "grasp_aluminum_box")


@pytest.fixture(scope="session")
def tiny_corpus(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("corpus")
    for obj in ("bottle", "aluminum_box"):
        record(
            RecordConfig(
                skill="grasp",
                object=obj,
                episodes=3,
                seed=0,
                width=32,
                height=32,
                max_steps=24,
                keep_failures=True,
                root=root,
                progress=False,
            )
        )
    return root


def tiny_config(corpus: Path, out: Path, **overrides) -> TrainConfig:
    from roboassist_vla.policies.roboassist_expert.configuration_roboassist_expert import (
        RoboAssistExpertConfig,
    )

    policy = RoboAssistExpertConfig(
        device="cpu",
        image_size=32,
        conv_channels=[8, 8],
        keypoints=4,
        trunk_dim=32,
        head_hidden=32,
        chunk_size=5,
        n_action_steps=5,
    )
    kwargs = dict(
        corpus=corpus,
        output_dir=out,
        experts=list(TINY_EXPERTS),
        validation_episodes=1,
        feature_views=2,
        backbone=StageConfig(steps=6, batch_size=8, lr=1e-3, save_every=3),
        expert=ExpertStageConfig(steps=5, batch_size=16, lr=1e-3),
        policy=policy,
    )
    kwargs.update(overrides)
    return TrainConfig(**kwargs)


@pytest.fixture(scope="session")
def make_tiny_config():
    """``make_tiny_config(corpus, out, **overrides)``: a TrainConfig of a few steps on a tiny backbone."""
    return tiny_config


@pytest.fixture(scope="session")
def tiny_run(tiny_corpus, tmp_path_factory) -> TrainConfig:
    cfg = tiny_config(tiny_corpus, tmp_path_factory.mktemp("train"))
    run(cfg)
    return cfg
