"""Pre/post-processing of the RoboAssist expert: LeRobot's default pipeline (batching, device, mean/std
normalisation of state and action with the expert's own dataset statistics; frames pass as [0, 1])."""

from __future__ import annotations

from typing import Any

import torch
from lerobot.processor import PolicyAction, PolicyProcessorPipeline, make_default_pre_post_processors

from roboassist_vla.policies.roboassist_expert.configuration_roboassist_expert import RoboAssistExpertConfig


def make_roboassist_expert_pre_post_processors(
    config: RoboAssistExpertConfig,
    dataset_stats: dict[str, dict[str, torch.Tensor]] | None = None,
) -> tuple[
    PolicyProcessorPipeline[dict[str, Any], dict[str, Any]],
    PolicyProcessorPipeline[PolicyAction, PolicyAction],
]:
    return make_default_pre_post_processors(config, dataset_stats, normalizer_device=config.device)
