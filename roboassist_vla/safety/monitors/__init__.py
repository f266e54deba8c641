"""L2 interaction-monitor backends: geometric (privileged state, ground truth) and VLM (HTTP)."""

from roboassist_vla.safety.monitors.geometric import GeometricMonitor, Proximity, closest_approach
from roboassist_vla.safety.monitors.vlm import VLMMonitor, parse_answer

__all__ = ["GeometricMonitor", "Proximity", "VLMMonitor", "closest_approach", "parse_answer"]
