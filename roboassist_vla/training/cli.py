"""``train.py``: argument handling for both paths (our stage-wise recipe, or LeRobot's trainer)."""

from __future__ import annotations

import logging
import sys

import draccus

from roboassist_vla.policies.errors import PolicyError
from roboassist_vla.training.config import TrainConfig
from roboassist_vla.training.run import run

OURS = "roboassist_expert"
# Stock policies train offline here: no hub, no wandb, no pretrained torchvision weights.
STOCK_DEFAULTS = ("--policy.push_to_hub=false", "--wandb.enable=false", "--policy.device=cpu")


def _stock_policy(argv: list[str]) -> str | None:
    for a in argv:
        if a.startswith("--policy.type="):
            name = a.split("=", 1)[1]
            return None if name == OURS else name
    return None


def main(argv: list[str]) -> int:
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    stock = _stock_policy(argv)
    if stock is not None:
        from lerobot.scripts.lerobot_train import main as lerobot_train_main  # the stock trainer's CLI

        given = {a.split("=", 1)[0] for a in argv}
        defaults = [d for d in STOCK_DEFAULTS if d.split("=", 1)[0] not in given]
        if stock in ("act", "diffusion") and "--policy.pretrained_backbone_weights" not in given:
            defaults.append("--policy.pretrained_backbone_weights=null")
        sys.argv = ["lerobot-train", *defaults, *argv]
        lerobot_train_main()
        return 0
    argv = [a for a in argv if a != f"--policy.type={OURS}"]
    try:
        cfg = draccus.parse(TrainConfig, args=argv)
        cards = run(cfg)
    except PolicyError as e:
        print(f"train.py: error: {e}", file=sys.stderr)
        return 2
    for name, card in cards.items():
        print(f"{name}: {card['stage2']} -> {cfg.output_dir / 'experts' / name}")
    return 0
