"""The deployment runtime end to end (kinematic base, no rendering): Algorithm 1 over real physics.

One short run per module (laceration repair restricted to its preparatory cup place: the agent
dispatches without waiting for the surgeon), shared by the end-to-end, agent-log and replay tests;
an L3 latch run; the skill-source registry; bad config values.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from roboassist_vla.planner.agent_step import replay
from roboassist_vla.planner.observations import Dispatch
from roboassist_vla.runtime.agent_log import AgentLog, command_json, read_log
from roboassist_vla.runtime.deployment import Deployment, make_method
from roboassist_vla.runtime.deployment_config import DeploymentConfig
from roboassist_vla.runtime.skill_sources import check_source, register_source, registered_sources
from roboassist_vla.sim.exceptions import ConfigError


def _cfg(tmp: Path, **overrides) -> DeploymentConfig:
    cfg = DeploymentConfig(procedure="laceration_repair", objects=("blue_capped_cup",), base="kinematic",
                           output_dir=tmp, budget_per_need_s=60.0, **overrides)  # fmt: skip
    cfg.surgeon.time_scale = 0.2
    cfg.rerun.enabled = False
    return cfg


@pytest.fixture(scope="module")
def placed(tmp_path_factory):
    """A deployment that places the cup on the handover table, with its agent log."""
    tmp = tmp_path_factory.mktemp("deploy")
    cfg = _cfg(tmp)
    log = AgentLog(tmp / "agent_log.jsonl")
    deployment = Deployment(cfg)
    result = deployment.run(log)
    log.close()
    return cfg, deployment, result, tmp / "agent_log.jsonl"


def test_the_agent_dispatches_a_grasp_and_its_effect_is_verified_on_the_simulation(placed):
    _, _, result, _ = placed
    grasps = [r for r in result.timeline if r.skill == "grasp_blue_capped_cup"]
    assert grasps and grasps[0].params == {"hand": "right", "site": "sterile_table"}
    # A grasp completes only when the simulation shows the cup held (hand contacts only, lifted).
    done = [r for r in grasps if r.status == "completed"]
    assert done and done[0].detail.startswith("holding the blue_capped_cup"), grasps
    assert done[0].detail.endswith("in the carry posture"), done[0].detail
    assert [r.skill for r in result.timeline].index("navigate") > result.timeline.index(done[0])


@pytest.mark.xfail(
    strict=True,
    reason="on the kinematic base the side wrap loses the cup at the base's first turn (measured at "
    "6.9 s, every contact gone in one 0.5 s window, after the carry stow); the walking base is measured "
    "by bench/deploy.py",
)
def test_the_agent_dispatches_skills_and_the_env_counts_the_delivery(placed):
    _, deployment, result, _ = placed
    skills = [(r.skill, r.status) for r in result.timeline]
    assert ("place", "completed") in skills, skills
    # Counted by the env's own predicate (at rest on the handover table, released), in its delivery log.
    assert [(o, m) for o, m, _ in result.deliveries] == [("blue_capped_cup", "place")]
    assert result.success, result.failure
    world = deployment.perception.world(deployment.objects)
    site = world.site_of("blue_capped_cup")
    assert site is not None and site.startswith("handover_table/slot_"), world.to_json()


def test_agent_log_replays_to_the_same_decisions(placed):
    cfg, deployment, _, path = placed
    header, observations, logged = read_log(path)
    assert header["method"] == deployment.method.method and len(observations) > 10
    agent = make_method(cfg, deployment.procedure)
    _, results = replay(agent, agent.initial_state(header["world"], header["time"]), observations)
    replayed = [[command_json(c) for c in r.commands] for r in results]
    assert replayed == logged
    assert any(isinstance(c, Dispatch) for r in results for c in r.commands)


def test_a_latched_l3_stops_all_motion_until_the_operator_resets(tmp_path):
    """A one-tick push on the right elbow while the grasp skill steps the base to its station latches L3
    (e^F): the skill fails, arms and base stay still while latched, and only the operator's reset lets
    the agent dispatch again (the cup untouched, it starts the grasp over)."""
    cfg = _cfg(tmp_path, operator_reset_s=(5.0,))
    trace: dict[str, list] = {
        "latched": [],
        "arm_speed": [],
        "base": [],
        "pushed": [],
        "targets": [],
        "station_ticks": [],
    }
    deployment: Deployment | None = None

    def push(dep: Deployment) -> None:
        env = dep.env
        elbow = env.model.body("right_elbow_link").id
        skill = dep.executor.skill
        acting = skill is not None and getattr(skill, "phase", "") == "station"
        trace["station_ticks"] += [env.time] if acting else []
        # Upward, so that the posture held from the latching tick keeps the hand off the table; a few
        # ticks into the step to the station (the perception decides when the grasp is dispatched).
        pushing = acting and not trace["pushed"] and len(trace["station_ticks"]) >= 5
        trace["pushed"] += [env.time] if pushing else []
        env.data.xfrc_applied[elbow, :3] = (0.0, 0.0, 400.0) if pushing else 0.0
        arm = [env.model.joint(j).dofadr[0] for j in env.layout.arm_joints()]
        trace["latched"].append((env.time, dep.safety.latched, dep.safety.sample.reason))
        speeds = np.abs(env.data.qvel[arm])
        trace["arm_speed"].append(
            (env.time, float(speeds.max()), env.layout.arm_joints()[int(speeds.argmax())])
        )
        trace["base"].append((env.time, *env.base_pose()))
        trace["targets"].append((env.time, env.controller.pd.targets.copy()))
        if env.time > 8.0:
            raise StopIteration

    deployment = Deployment(cfg, on_step=push)
    with pytest.raises(StopIteration):
        deployment.run()
    latched = [t for t, flag, _ in trace["latched"] if flag]
    assert latched and latched[0] < 1.5, "the push latched L3"
    reasons = {r for _, flag, r in trace["latched"] if flag}
    assert max(latched) < 5.2, f"the latch held until the operator's reset at 5 s, then released: {reasons}"
    assert latched[-1] - latched[0] > 3.0, "nothing but the reset released it"
    failed = [r for r in deployment.executor.timeline if r.status == "failed"]
    assert failed and failed[0].detail.startswith("safety: L3 latched"), deployment.executor.timeline
    # The push flings the arm; the damped hold brings it back to the posture of the latching tick and
    # keeps every joint target there (the cup it let go of may still bump the hand once).
    window = (latched[0] + 0.1, latched[-1])
    targets = np.array([q for t, q in trace["targets"] if window[0] < t < window[1]])
    assert len(targets) > 100 and np.ptp(targets, axis=0).max() == 0.0, "a joint target changed while latched"
    still = np.array([s for t, s, _ in trace["arm_speed"] if latched[0] + 1.5 < t < latched[-1]])
    assert np.median(still) < 0.03, f"arms moved while latched: {np.median(still):.3f} rad/s"
    poses = np.array([p[1:] for p in trace["base"] if latched[0] < p[0] < latched[-1]])
    assert np.ptp(poses, axis=0).max() < 1e-6, "the base moved while latched"
    assert deployment.executor.task is not None and deployment.executor.started > 5.0, (
        "after the reset the agent dispatched again"
    )


def test_learned_source_runs_the_shipped_expert_on_the_deployment_world(tmp_path):
    from roboassist_vla.runtime.expert_view import ExpertView
    from roboassist_vla.runtime.skill_sources import make_policy

    assert {"scripted", "learned"} <= set(registered_sources())
    deployment = Deployment(_cfg(tmp_path, skills=type(_cfg(tmp_path).skills)(source="learned")))
    obs, info = deployment.env.reset(seed=0)
    view = ExpertView(deployment.env, "blue_capped_cup")
    policy = make_policy("learned", "grasp", "blue_capped_cup", view)
    policy.reset(0)
    actions = [policy.act(view.observation(obs), info) for _ in range(3)]
    assert policy.expert.config.expert == "grasp_blue_capped_cup"
    assert all(a.shape == (13,) and np.isfinite(a).all() for a in actions)
    with pytest.raises(ConfigError, match=r"skills\.source='nope'") as err:
        check_source("nope")
    assert "\n" not in str(err.value)


def test_a_registered_source_is_used(tmp_path):
    built = []

    def factory(skill, obj, view):
        built.append((skill, obj))
        raise RuntimeError("this policy cannot start")

    register_source("test_failing", factory)
    cfg = _cfg(tmp_path, skills=type(_cfg(tmp_path).skills)(source="test_failing"))
    cfg.agent = type(cfg.agent)(max_failures_per_requirement=0)
    result = Deployment(cfg).run()
    assert built and built[0] == ("grasp", "blue_capped_cup")
    assert result.timeline[0].status == "failed" and "policy raised RuntimeError" in result.timeline[0].detail
    assert not result.success and result.aborted


@pytest.mark.parametrize(
    ("field", "value"),
    [("method", "greedy"), ("perception", "frames"), ("decision_hz", 0.0), ("noslip_iterations", -1)],
)
def test_bad_config_is_one_line_naming_the_field(tmp_path, field, value):
    with pytest.raises(ConfigError, match=field):
        DeploymentConfig(**{field: value})
