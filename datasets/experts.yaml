# The corpus the shipped action experts were trained on (a CPU-sized subset of full.yaml): 100 bottle
# grasps, 50 cup grasps, 30 scripted attempts per other grasp class, place and handover with each held
# class (8 each), two-hand places of drape and box (10 each); successes only, 96x96 frames, 3 cameras.
#   roboassist build-corpus --recipe=datasets/experts.yaml --root=outputs/datasets/experts --resume=true
description: expert corpus - 100 bottle + 50 cup + 30 per other grasp class, 40 place, 20 two-hand place, 40 handover
defaults:
  source: scripted
  fps: 30
  cameras: [global, head, wrist]
  width: 96
  height: 96
  keep_failures: false
datasets:
  - {skill: grasp, object: bottle, episodes: 100, seed: 0}
  - {skill: grasp, object: blue_capped_cup, episodes: 50, seed: 0}
  - {skill: grasp, object: syringe, episodes: 30, seed: 0}
  - {skill: grasp, object: surgical_instrument, episodes: 30, seed: 0}
  - {skill: grasp, object: gauze, episodes: 30, seed: 0}
  - {skill: grasp, object: surgical_drape, episodes: 30, seed: 0}
  - {skill: grasp, object: aluminum_box, episodes: 30, seed: 0}
  - {skill: place, object: bottle, episodes: 8, seed: 0}
  - {skill: place, object: blue_capped_cup, episodes: 8, seed: 10000}
  - {skill: place, object: gauze, episodes: 8, seed: 20000}
  - {skill: place, object: syringe, episodes: 8, seed: 30000}
  - {skill: place, object: surgical_instrument, episodes: 8, seed: 40000}
  - {skill: place, object: surgical_drape, episodes: 10, seed: 50000}
  - {skill: place, object: aluminum_box, episodes: 10, seed: 60000}
  - {skill: handover, object: bottle, episodes: 8, seed: 0}
  - {skill: handover, object: blue_capped_cup, episodes: 8, seed: 10000}
  - {skill: handover, object: gauze, episodes: 8, seed: 20000}
  - {skill: handover, object: syringe, episodes: 8, seed: 30000}
  - {skill: handover, object: surgical_instrument, episodes: 8, seed: 40000}
