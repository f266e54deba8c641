# The training corpus of the per-skill expert policies: scripted demonstrations of every skill, full
# episodes (each task's own length cap), successes only, 96x96 frames from the three cameras.
# Seeds are disjoint per dataset entry, so no two demonstrations of a dataset share a seed.
#   roboassist build-corpus --recipe=datasets/full.yaml --root=outputs/datasets/full
# (resumable: the same command with --resume=true continues an interrupted build)
description: training corpus - 200 scripted attempts per grasp class, 300 place + 120 two-hand place, 300 handover (60 per held class)
defaults:
  source: scripted
  fps: 30
  cameras: [global, head, wrist]
  width: 96
  height: 96
  keep_failures: false
datasets:
  - {skill: grasp, objects: all, episodes: 200, seed: 0}
  - {skill: place, object: bottle, episodes: 60, seed: 0}
  - {skill: place, object: blue_capped_cup, episodes: 60, seed: 10000}
  - {skill: place, object: gauze, episodes: 60, seed: 20000}
  - {skill: place, object: syringe, episodes: 60, seed: 30000}
  - {skill: place, object: surgical_instrument, episodes: 60, seed: 40000}
  # Two-hand places (26-dim actions) go to their own dataset, roboassist/place_two_hand.
  - {skill: place, object: surgical_drape, episodes: 60, seed: 50000}
  - {skill: place, object: aluminum_box, episodes: 60, seed: 60000}
  - {skill: handover, object: bottle, episodes: 60, seed: 0}
  - {skill: handover, object: blue_capped_cup, episodes: 60, seed: 10000}
  - {skill: handover, object: gauze, episodes: 60, seed: 20000}
  - {skill: handover, object: syringe, episodes: 60, seed: 30000}
  - {skill: handover, object: surgical_instrument, episodes: 60, seed: 40000}
