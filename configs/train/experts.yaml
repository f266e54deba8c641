# The shipped experts' recipe (python train.py --config_path=configs/train/experts.yaml).
# Stage 1 trains the shared backbone and every head on the corpus of datasets/experts.yaml; stage 2
# fine-tunes each expert's trunk and head on cached camera features (encoders frozen).
corpus: outputs/datasets/experts
output_dir: outputs/train/experts
stage: all
seed: 0
validation_episodes: 4
feature_views: 4
fp16: true
backbone:
  steps: 4000
  batch_size: 64
  lr: 0.001
  save_every: 250
expert:
  steps: 1500
  batch_size: 256
  lr: 0.0003
policy:
  image_size: 64
  chunk_size: 20
  n_action_steps: 10
