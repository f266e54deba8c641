"""Deployment runtime: the glue between the planner, the skills, the controller and the safety layers.

Today: L1 navigation regulation on the controller's velocity hook, and the approach episode the
demo runs. Algorithm 1's loop and the skill executor land here next.
"""
