# The test corpus: 2 short (30-step) scripted episodes per skill at 32x32 (the smallest frame the AV1 encoder
# takes). Failures are kept, so the corpus has its episodes whatever the experts achieve in 30 steps.
#   roboassist build-corpus --recipe=datasets/small.yaml --root=outputs/datasets/small
description: tests - 2 short episodes per skill, tiny frames
defaults:
  source: scripted
  fps: 30
  cameras: [global, head, wrist]
  width: 32
  height: 32
  max_steps: 30
  keep_failures: true
datasets:
  - {skill: grasp, object: bottle, episodes: 2, seed: 0}
  - {skill: place, object: gauze, episodes: 2, seed: 0}
  - {skill: handover, object: gauze, episodes: 2, seed: 0, max_steps: 100}  # the expert holds back until the palm is offered (~2.2 s)
