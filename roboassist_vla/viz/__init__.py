"""Rerun visualisation of rollouts: camera streams, joint states, scalars and events."""

from roboassist_vla.viz.rerun_logger import RolloutLogger

__all__ = ["RolloutLogger"]
