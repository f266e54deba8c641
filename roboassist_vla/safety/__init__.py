"""Cross-layer safety of RoboAssist (paper, "Cross-Layer Safety Architecture"), as pure logic.

* L1 navigation regulation: :mod:`.clearance` (d to Ω_op), :mod:`.velocity_scaling` (α(d)),
  :mod:`.navigation_regulator` (v_cmd = 0 if d ≤ 0 else α(d)·v_nom).
* L2 interaction regulation: :mod:`.interaction_monitor` (``assess(frames, state)``),
  :mod:`.monitors` (geometric, VLM), :mod:`.handover_regulator` (interrupt, avoid, resume after K).
* L3 runtime supervision: :mod:`.detectors` (e^F, e^V, e^O), :mod:`.latch`
  (ℓ_t = e_t ∨ (ℓ_{t−1} ∧ ¬r_ext)), :mod:`.runtime_supervisor`.
* :mod:`.arbiter` (L3 > L2 > L1, intervention log), :mod:`.command`, :mod:`.config`,
  :mod:`.fault_injection`, :mod:`.exceptions`.

No MuJoCo, no torch: the simulator feeds in geometry, proprioception arrays and frames.
"""

from roboassist_vla.safety.arbiter import ArbiterResult, Intervention, InterventionLog, Layer, SafetyArbiter
from roboassist_vla.safety.clearance import Disc, OrientedBox, ProtectedRegion
from roboassist_vla.safety.command import HOLD, BaseVelocity, MotionCommand
from roboassist_vla.safety.config import (
    HandoverConfig,
    NavigationConfig,
    SafetyConfig,
    SupervisorConfig,
    VLMMonitorConfig,
)
from roboassist_vla.safety.geometry import Capsule
from roboassist_vla.safety.handover_regulator import HandoverDecision, HandoverMode, HandoverRegulator
from roboassist_vla.safety.interaction_monitor import (
    Assessment,
    BodyPart,
    Frames,
    InteractionMonitor,
    InteractionState,
    Label,
    PartKind,
)
from roboassist_vla.safety.latch import Latch, latch_next
from roboassist_vla.safety.navigation_regulator import NavigationDecision, NavigationRegulator
from roboassist_vla.safety.runtime_supervisor import (
    BodyRegion,
    Proprioception,
    RuntimeSupervisor,
    SupervisorStatus,
)
from roboassist_vla.safety.velocity_scaling import (
    LinearRampScaling,
    SpeedSeparationScaling,
    VelocityScaling,
    make_velocity_scaling,
)

__all__ = [
    "HOLD",
    "ArbiterResult",
    "Assessment",
    "BaseVelocity",
    "BodyPart",
    "BodyRegion",
    "Capsule",
    "Disc",
    "Frames",
    "HandoverConfig",
    "HandoverDecision",
    "HandoverMode",
    "HandoverRegulator",
    "InteractionMonitor",
    "InteractionState",
    "Intervention",
    "InterventionLog",
    "Label",
    "Latch",
    "Layer",
    "LinearRampScaling",
    "MotionCommand",
    "NavigationConfig",
    "NavigationDecision",
    "NavigationRegulator",
    "OrientedBox",
    "PartKind",
    "Proprioception",
    "ProtectedRegion",
    "RuntimeSupervisor",
    "SafetyArbiter",
    "SafetyConfig",
    "SpeedSeparationScaling",
    "SupervisorConfig",
    "SupervisorStatus",
    "VLMMonitorConfig",
    "VelocityScaling",
    "latch_next",
    "make_velocity_scaling",
]
