"""Deployment runtime: the glue between the planner, the skills, the controller and the safety layers.

- ``navigation_safety``: L1 α(d) on the whole-body controller's velocity hook.
- ``proprioception``: the L3 supervisor's inputs read from MuJoCo each control tick.
- ``interaction_state``: privileged capsules and velocities for the geometric L2 monitor.
- ``supervised_control`` / ``supervised_whole_body``: every tick through L3 > L2 > L1 and the one
  ``SafetyArbiter`` before commands reach a skill env or the walking robot's ``data.ctrl``.
- ``ee_velocity``: end-effector velocity (L2's avoidance) to arm joint targets.
- ``sim_faults`` / ``safety_scenarios``: physical fault injection and the scenarios tests and
  benchmarks share.
- ``approach_episode``: the demo's episode (walking G1 in the operating room under L1).

Algorithm 1's loop (planner → skill executor) lands here next.
"""
