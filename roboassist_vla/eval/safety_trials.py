"""Safety trials beyond :mod:`roboassist_vla.runtime.safety_scenarios`'s: the VLM pathway in the loop
and the L1 navigation profile of a straight approach. Shared by ``bench/safety_sim.py`` and the
``safety`` suite.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

import roboassist_vla.sim  # noqa: F401  (MUJOCO_GL before mujoco renders)
from roboassist_vla.control import VelocityCommand, WholeBodyCommand, WholeBodyController
from roboassist_vla.envs.tasks import HandoverEnv
from roboassist_vla.perception.interaction_classifier.frames import CameraFrameSource
from roboassist_vla.runtime import safety_scenarios as sc
from roboassist_vla.runtime.navigation_safety import L1VelocityRegulator
from roboassist_vla.runtime.supervised_control import SupervisedEnv
from roboassist_vla.runtime.vlm_oracle import OracleVLMServer
from roboassist_vla.safety import SafetyConfig, VLMMonitorConfig
from roboassist_vla.safety.arbiter import Layer
from roboassist_vla.safety.clearance import Disc, ProtectedRegion
from roboassist_vla.safety.config import HandoverConfig, NavigationConfig
from roboassist_vla.safety.monitors import GeometricMonitor, VLMMonitor
from roboassist_vla.safety.navigation_regulator import NavigationRegulator
from roboassist_vla.sim.robot import G1Config
from roboassist_vla.sim.stage import StageConfig, build_stage


@dataclass(frozen=True)
class VLMTrial:
    """One sudden-hand-motion trial with the VLM as L2: trigger → avoidance (None: no response),
    whether the handover resumed, whether any frame sent to the VLM showed the risk, and each answer
    the loop got: (control tick it reached the loop, tick of the frames it judged, label)."""

    latency_ticks: int | None
    dt_s: float
    resumed: bool
    risk_frame_sent: bool
    answers: tuple[tuple[int, int, str], ...] = ()


def vlm_dart_trial(env: HandoverEnv, source: CameraFrameSource, delay_s: float, seed: int) -> VLMTrial:
    """The surgeon's hand darts during the handover approach; L2 is :class:`VLMMonitor` against the
    local OpenAI-protocol oracle server (``runtime.vlm_oracle``), which answers the geometric ground
    truth of the frames it is sent at once; the monitor models each answer as taking ``delay_s``
    simulated seconds (``VLMMonitorConfig.simulated_latency_s``), so the same seed gives the same
    trial however loaded the machine is. It stands in for a remote VLM: the response time measures
    the pathway (frame sampling, one request in flight, staleness rules, the regulator's reaction)
    around a model of that answer time, not a model.

    ``max_assessment_age_s`` is raised to 2·delay + 0.1 s (the config's rule for slow backends), else
    every answer would be stale; K = 3 safe answers arrive before the dart. The dart's onset is drawn
    from ``seed`` uniformly over one request cycle (an answer every ``ceil(delay / dt)`` ticks): frames
    are sampled once per answer, so that phase decides whether a frame shows the dart, and with the
    answers on a fixed tick grid a fixed onset would give every seed the same phase."""
    dt = env.control_dt
    cycle = max(1, math.ceil(delay_s / dt - 1e-6))
    phase = int(np.random.default_rng(seed).integers(cycle))

    def clock() -> float:
        return env.time

    cfg = SafetyConfig(handover=HandoverConfig(max_assessment_age_s=2.0 * delay_s + 0.1))
    approach = round((3 * delay_s + 0.5) / dt) + 10 + phase
    with OracleVLMServer() as server:
        vlm_cfg = VLMMonitorConfig(
            base_url=server.base_url, model="oracle", timeout_s=6.0, simulated_latency_s=delay_s
        )
        # The wall-clock bound of a reply due in simulated time: generous, for a loaded machine.
        vlm = VLMMonitor(vlm_cfg, clock=clock, socket_timeout_s=600.0)
        truth = server.labelling(GeometricMonitor(cfg.geometric))
        sup = SupervisedEnv(env, cfg, monitor=vlm, frames=source.capture, reference=truth)
        n = approach + round(3 * delay_s / dt) + 60
        record = sc.hand_dart_trial(sup, seed=seed, approach_ticks=approach, n_ticks=n)
    latency = record.latency_ticks((Layer.L2_INTERACTION,))
    # With one request in flight, frames are sampled once per answer: a dart shorter than that can
    # fall between two frames, and then no frame the VLM saw showed a risk.
    sent = any(t.submitted and t.reference and not t.reference.is_safe for t in record.ticks)
    answers = tuple(
        (record.tick_of(t), round(t.assessment.observed_at_s / dt), t.assessment.label.value)
        for t in record.ticks
        if t.assessment is not None
    )
    return VLMTrial(latency, dt, record.modes()[-1].value == "nominal", sent, answers)


@dataclass(frozen=True)
class NavigationProfile:
    """A straight approach to Ω_op under L1, sampled every ``every`` 50 Hz ticks: time (s), the
    pelvis' clearance d_t to Ω_op (m; negative inside), α, nominal and commanded forward speed, and
    the base's measured forward speed (m/s, world x)."""

    t_s: list[float]
    d_m: list[float]
    alpha: list[float]
    v_nom_mps: list[float]
    v_cmd_mps: list[float]
    v_base_mps: list[float]


def navigation_approach(
    seed: int,
    v_nom_mps: float = 0.5,
    region_center_m: tuple[float, float] = (3.0, 0.0),
    region_radius_m: float = 0.5,
    duration_s: float = 12.0,
    every: int = 5,
    cfg: NavigationConfig | None = None,
) -> NavigationProfile:
    """The walking G1 (RL locomotion, 50 Hz) commanded straight at ``v_nom_mps`` towards a disc Ω_op
    (``region_center_m``, ``region_radius_m``, world frame, m) with L1 on every command, for
    ``duration_s`` simulated seconds; ``seed`` draws the controller's start noise."""
    model, names = build_stage(StageConfig(robot=G1Config(onboard_cameras=False)))
    data = mujoco.MjData(model)
    region = ProtectedRegion((Disc(np.array(region_center_m), region_radius_m),))
    l1 = L1VelocityRegulator(region, NavigationRegulator.from_config(cfg or NavigationConfig()))
    controller = WholeBodyController(model, names, regulate=l1)
    controller.reset(data, seed=seed)
    out = NavigationProfile([], [], [], [], [], [])
    command = WholeBodyCommand(VelocityCommand(vx=v_nom_mps))
    x_prev, t_prev = controller.base_state(data).x, data.time
    for k in range(round(duration_s * 50)):
        controller.step(data, command)
        if k % every or l1.last is None or l1.last_nominal is None:
            continue
        x = controller.base_state(data).x
        out.t_s.append(float(data.time))
        out.d_m.append(float(l1.last.clearance_m))
        out.alpha.append(float(l1.last.alpha))
        out.v_nom_mps.append(float(l1.last_nominal.vx))
        out.v_cmd_mps.append(float(l1.last.command.vx))
        out.v_base_mps.append(float((x - x_prev) / max(data.time - t_prev, 1e-9)))
        x_prev, t_prev = x, data.time
    return out
