"""L2 in the deployment's body supervision (kinematic base, real physics): the interaction monitor judges
every tick of a handover and the arbiter (L3 > L2 > L1) holds the arm until the regulator resumes."""

from __future__ import annotations

import draccus
import numpy as np
import pytest

from roboassist_vla.envs.workflow import WorkflowEnv
from roboassist_vla.runtime.body_supervision import BodySupervision
from roboassist_vla.runtime.deployment import Deployment
from roboassist_vla.runtime.deployment_config import DeploymentConfig
from roboassist_vla.runtime.handover_l2 import HandoverL2, make_monitor
from roboassist_vla.runtime.skills.context import ready_action
from roboassist_vla.safety import Layer
from roboassist_vla.safety.config import SafetyConfig
from roboassist_vla.safety.monitors.cascade import CascadeMonitor
from roboassist_vla.safety.monitors.geometric import GeometricMonitor
from roboassist_vla.sim.exceptions import ConfigError
from roboassist_vla.sim.robot import RIGHT_ARM_JOINTS


@pytest.fixture(scope="module")
def world():
    env = WorkflowEnv(procedure="minor_excision", base="kinematic", obs_type="state", arms="both")
    yield env
    env.close()


def test_l2_holds_the_arm_until_fresh_safe_assessments_then_passes_the_handover_motion(world):
    env = world
    cfg = SafetyConfig()
    monitor, frames = make_monitor("geometric", cfg, env.model, lambda: env.time)
    l2 = HandoverL2(env.model, env.scene.surgeon, RIGHT_ARM_JOINTS, cfg, monitor, frames, rate_hz=30.0)
    sup = BodySupervision(env, cfg, True, l2)
    active = [False]
    sup.handover_active = lambda: active[0]
    env.reset(seed=0)
    right = 13 * env.layout.sides.index("right")
    nominal = ready_action(env)
    nominal[right + 1] -= 0.3  # the handover's arm motion: the shoulder rolls out
    # Outside a handover the command is not L2's: passed as given, nothing judged.
    out = sup.filter(nominal)
    np.testing.assert_allclose(out[right : right + 7], nominal[right : right + 7])
    assert l2.sample.assessments == 0
    active[0] = True
    modes, arms = [], []
    for _ in range(12):
        out = sup.filter(nominal)
        modes.append(l2.sample.mode)
        arms.append(out[right : right + 7].copy())
        env.step(out)
    k = cfg.handover.resume_after_safe
    assert modes[0] == "PAUSED" and "NOMINAL" in modes, modes
    first = modes.index("NOMINAL")
    assert first >= k - 1, "resumes only after K fresh safe assessments"
    # Paused: the arm is held where it stood (not the commanded shoulder roll); nominal: the command.
    assert abs(arms[0][1] - nominal[right + 1]) > 0.2
    np.testing.assert_allclose(arms[-1], nominal[right : right + 7])
    assert any(r.layer is Layer.L2_INTERACTION for r in sup.log.records)
    assert l2.sample.assessments == 12 and l2.decisions[0][1] == "PAUSED"


def test_deployment_runs_the_configured_monitor_in_the_loop_and_rejects_unknown_ones(tmp_path):
    cfg = DeploymentConfig(procedure="laceration_repair", objects=("blue_capped_cup",), base="kinematic",
                           output_dir=tmp_path)  # fmt: skip
    deployment = Deployment(cfg)
    assert isinstance(deployment.safety.l2, HandoverL2)
    assert isinstance(deployment.safety.l2.monitor, GeometricMonitor)
    assert Deployment(DeploymentConfig(base="kinematic", l2=False, output_dir=tmp_path)).safety.l2 is None
    with pytest.raises(ConfigError, match="monitor"):
        DeploymentConfig(monitor="oracle")


def test_the_deployment_cascade_is_real_time_unless_its_endpoint_is_a_double(world):
    # The deployment's VLM is the user's endpoint (safety.vlm): a real model answers in real time; a
    # double answering at once gets its latency modelled on the simulated clock from the CLI.
    real, frames = make_monitor("cascade", SafetyConfig(), world.model, lambda: world.time)
    frames.__self__.close()  # the renderer behind the hook: nothing is rendered here
    assert isinstance(real, CascadeMonitor) and not real.vlm.schedule.simulated
    cfg = draccus.parse(DeploymentConfig, args=["--monitor=cascade", "--safety.vlm.simulated_latency_s=4.8"])
    double, frames = make_monitor(cfg.monitor, cfg.safety, world.model, lambda: world.time)
    frames.__self__.close()
    assert double.vlm.schedule.latency_s == 4.8
