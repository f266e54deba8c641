"""L2 interaction-monitor backends: geometric (privileged state, ground truth), VLM (HTTP) and the
cascade of a fast monitor with the VLM."""

from roboassist_vla.safety.monitors.cascade import CascadeMonitor
from roboassist_vla.safety.monitors.geometric import GeometricMonitor, Proximity, closest_approach
from roboassist_vla.safety.monitors.vlm import VLMMonitor, parse_answer

__all__ = [
    "CascadeMonitor",
    "GeometricMonitor",
    "Proximity",
    "VLMMonitor",
    "closest_approach",
    "parse_answer",
]
