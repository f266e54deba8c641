# `roboassist deploy --config_path=configs/deploy.yaml`: the deployment's settings (flags override them).
# The paper's example: disinfection gates the surgical instrument and the gauze; one request-order
# update swaps them; the walking G1 with scripted skills and camera perception of the tables.
procedure: minor_excision
objects: [surgical_instrument, gauze]
seed: 0
method: roboassist          # roboassist | fullreplan | reactive | fsm
base: walking               # walking | kinematic (tests only)
perception: camera          # camera (table inventory from the head and global frames) | privileged (the ablation)
monitor: geometric          # L2 during every handover: geometric | learned | cascade (geometric + safety.vlm)
l2: true
l2_rate_hz: 10.0
decision_hz: 5.0
budget_per_need_s: 75.0
operator_reset_s: []
output_dir: outputs/deploy
skills:
  source: scripted          # scripted | learned (once a learned source is registered)
surgeon:
  time_scale: 0.3           # stage durations of procedures.yaml scaled (the agent predicts from the same)
  order_update: true
  update_window: [0.1, 0.7]
rerun:
  enabled: true
  cameras: [global, head, right_wrist]
  every_s: 0.5
  width: 320
  height: 240
backend:
  type: deterministic       # deterministic | llm (OpenAI-compatible)
