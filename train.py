"""Fine-tune the action experts.

    python train.py --config_path=configs/train/experts.yaml            # stage 1 + stage 2, every expert
    python train.py --stage=experts --experts='[grasp_bottle]' --resume=true
    accelerate launch --num_processes=2 --cpu train.py ...               # several processes / machines
    python train.py --policy.type=act --dataset.repo_id=roboassist/grasp_bottle --dataset.root=...  # stock

With ``--policy.type`` naming another LeRobot policy (act, diffusion, ...), this is LeRobot's own
trainer on the same datasets (offline defaults filled in); otherwise it is the stage-wise recipe of
:mod:`roboassist_vla.training` for ``roboassist_expert``.
"""

from __future__ import annotations

import sys

from roboassist_vla.training.cli import main

if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
