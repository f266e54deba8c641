# `roboassist demo --config_path=configs/demo.yaml`: the main job's settings (flags override them).
output_dir: outputs/demo
robot:
  hand: inspire
  mesh_quality: decimated
  floating_base: false
render:
  width: 640
  height: 480
  shadows: false
  reflections: false
  offsamples: 0
