"""The deployment's settings (draccus: every field is a ``--a.b=c`` flag of ``roboassist deploy``)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from roboassist_vla.envs.workflow import WorkflowBase
from roboassist_vla.paths import outputs_root
from roboassist_vla.planner.agent_state import AgentConfig
from roboassist_vla.planner.backends.config import BackendConfig
from roboassist_vla.planner.symbolic_episode import SymbolicEpisodeConfig
from roboassist_vla.runtime.skills.context import SkillLimits
from roboassist_vla.safety.config import SafetyConfig
from roboassist_vla.sim.exceptions import ConfigError

METHODS = ("roboassist", "fullreplan", "reactive", "fsm")
PERCEPTION = ("privileged", "camera")  # the sources of runtime/perception_sources.py
MONITORS = ("geometric", "learned", "cascade")


@dataclass
class SkillsConfig:
    """Manipulation skills' controllers and time limits."""

    # A registered source (roboassist_vla.runtime.skill_sources): scripted, or learned once registered.
    source: str = "scripted"
    limits: SkillLimits = field(default_factory=SkillLimits)


@dataclass
class SurgeonConfig:
    """The simulated surgeon (the symbolic simulator's noise model, see planner/symbolic_episode.py)."""

    # Stage durations of procedures.yaml times this factor (the agent predicts from the same ranges).
    time_scale: float = 0.3
    order_update: bool = True
    # ``any``: an update may move the next delivery; ``later``: only the ones after it.
    update_target: str = "any"
    # The update comes at this fraction range of the nominal procedure time (the default: while the
    # first delivery of the paper's example is being prepared).
    update_window: tuple[float, float] = (0.1, 0.4)
    p_voice: float = 0.75
    p_visual: float = 0.7
    p_false_positive: float = 0.12
    confirm_after_s: float = 8.0

    def episode_config(self) -> SymbolicEpisodeConfig:
        """The symbolic simulator's surgeon settings these stand for (its seeded draws drive the run)."""
        return SymbolicEpisodeConfig(
            order_update=self.order_update, update_target=self.update_target,
            update_window=self.update_window, p_voice=self.p_voice, p_visual=self.p_visual,
            p_false_positive=self.p_false_positive, confirm_after_s=self.confirm_after_s,
        )  # fmt: skip


@dataclass
class RerunConfig:
    """The recording: cameras rendered every ``every_s`` simulated seconds at ``width`` x ``height``."""

    enabled: bool = True
    cameras: tuple[str, ...] = ("global", "head", "right_wrist")
    every_s: float = 0.5
    width: int = 320
    height: int = 240
    # Stream to a running viewer instead of only writing deploy.rrd.
    spawn: bool = False


@dataclass
class DeploymentConfig:
    """One deployment run: procedure, seed, planner, skills, safety, surgeon, outputs."""

    # Default: the paper's example, minor excision's disinfection gating the instrument and the gauze.
    procedure: str = "minor_excision"
    # Only these needs of the procedure (empty: all); the stages up to the last one are performed.
    objects: tuple[str, ...] = ("surgical_instrument", "gauze")
    seed: int = 0
    method: str = "roboassist"
    base: WorkflowBase = "walking"
    perception: str = "camera"
    # L2's interaction monitor during every handover: geometric (ISO/TS 15066 speed and separation on
    # the privileged state), learned (the CNN on rendered frames) or cascade (geometric + the VLM
    # endpoint of safety.vlm as a veto: a real model in real time, or a double answering at once with
    # safety.vlm.simulated_latency_s modelling its latency in simulated time).
    monitor: str = "geometric"
    l2: bool = True
    # How often the monitor judges during a handover (s⁻¹); the regulator steps every tick.
    l2_rate_hz: float = 10.0
    # Decision cycles per second (the agent's Algorithm 1 loop; skills tick at the 30 Hz control rate).
    decision_hz: float = 5.0
    # Task budget: Σ stage max durations + this many seconds per need (the paper's success definition).
    budget_per_need_s: float = 75.0
    # Stop after this much simulated time (s) even if the budget is not spent (0: no such limit).
    max_sim_s: float = 0.0
    # MuJoCo's noslip pass in the deployment world (iterations per step; 0: off, as every other env).
    # 10 stops the instrument creeping out of its lateral pinch on the walk (bench/carry.py seeds 0-9:
    # held after transport 7/9 vs 0/5) but stalls the gauze handover's move over the surgeon's palm
    # (deployment seed 0: "did not finish in 20 s (phase over)", delivered without it) and makes a
    # physics step ~2.3x slower (real-time factor 2.6 -> 1.15): off until the handover works with it.
    noslip_iterations: int = 0
    # Simulated times (s) at which the operator presses the L3 reset.
    operator_reset_s: tuple[float, ...] = ()
    l3: bool = True
    output_dir: Path = field(default_factory=lambda: outputs_root() / "deploy")
    run_name: str = ""
    skills: SkillsConfig = field(default_factory=SkillsConfig)
    surgeon: SurgeonConfig = field(default_factory=SurgeonConfig)
    rerun: RerunConfig = field(default_factory=RerunConfig)
    agent: AgentConfig = field(default_factory=AgentConfig)
    backend: BackendConfig = field(default_factory=BackendConfig)
    # Last on purpose: draccus 0.11 fails reading the docstring of a nested config that ends a class.
    safety: SafetyConfig = field(default_factory=SafetyConfig)

    def __post_init__(self) -> None:
        choices = {"method": METHODS, "perception": PERCEPTION, "monitor": MONITORS}
        for name, allowed in choices.items():
            if getattr(self, name) not in allowed:
                raise ConfigError(name, getattr(self, name), f"one of {list(allowed)}")
        if not self.l2_rate_hz > 0.0:
            raise ConfigError("l2_rate_hz", self.l2_rate_hz, "> 0")
        if not self.decision_hz > 0.0:
            raise ConfigError("decision_hz", self.decision_hz, "> 0")
        if not self.surgeon.time_scale > 0.0:
            raise ConfigError("surgeon.time_scale", self.surgeon.time_scale, "> 0")
        if self.noslip_iterations < 0:
            raise ConfigError("noslip_iterations", self.noslip_iterations, ">= 0")

    @property
    def name(self) -> str:
        return self.run_name or f"{self.procedure}-{self.method}-seed{self.seed}"
