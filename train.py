"""Fine-tune the action experts: `python train.py --policy.type=... --dataset.root=...`.

Thin entry over roboassist_vla and LeRobot's trainer. The expert policy (shared backbone,
per-object grasp experts, shared place/handover experts) lands with its issue; until then this
entry says so instead of pretending to train.
"""

import sys

if __name__ == "__main__":
    print("train.py: expert training is not implemented yet (see docs/ARCHITECTURE.md, 'Not yet built')",
          file=sys.stderr)  # fmt: skip
    sys.exit(2)
