"""The workflow env: walking base through the whole-body controller, deliveries and the success predicate."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from roboassist_vla.control import WholeBodyController
from roboassist_vla.envs.predicates import Delivery, workflow_check
from roboassist_vla.envs.workflow import WorkflowEnv, load_procedures, procedure_needs
from roboassist_vla.sim.exceptions import ConfigError
from roboassist_vla.sim.scene.tables import HANDOVER_TABLE

NEEDS = (("surgical_drape", "place"), ("bottle", "handover"), ("gauze", "handover"))


def _deliver(*items: tuple[str, str]) -> list[Delivery]:
    return [Delivery(obj, mode, float(t)) for t, (obj, mode) in enumerate(items)]


def test_workflow_check_needs_every_delivery_in_order_and_nothing_unplanned():
    assert workflow_check(NEEDS, _deliver(*NEEDS)).success
    partial = workflow_check(NEEDS, _deliver(*NEEDS[:2]))
    assert partial.in_order and not partial.complete and not partial.success
    swapped = workflow_check(NEEDS, _deliver(NEEDS[0], NEEDS[2], NEEDS[1]))
    assert swapped.complete and not swapped.in_order and not swapped.success
    extra = workflow_check(NEEDS, _deliver(*NEEDS, ("syringe", "handover")))
    assert extra.unplanned == ("syringe",) and not extra.success
    wrong_mode = workflow_check(NEEDS, _deliver(("surgical_drape", "handover"), *NEEDS[1:]))
    assert wrong_mode.unplanned == ("surgical_drape",) and not wrong_mode.complete


def test_procedure_needs_follow_the_yaml_order():
    needs = procedure_needs(load_procedures()["minor_excision"])
    assert needs[:2] == (("surgical_drape", "place"), ("bottle", "handover"))
    assert all(mode in ("handover", "place") for _, mode in needs)


@pytest.fixture(scope="module")
def walking_env():
    env = WorkflowEnv(obs_type="state")
    yield env
    env.close()


def test_walking_base_is_the_default_and_walks_under_the_policy(walking_env):
    env = walking_env
    assert isinstance(env.controller, WholeBodyController) and env.model.opt.timestep == 0.002
    obs, _ = env.reset(seed=0)
    start = env.base_pose()
    action = np.concatenate([obs["agent_pos"][:13], [-0.3, 0.0, 0.0]]).astype(np.float32)
    for _ in range(45):  # 1.5 s backing away from the sterile table
        obs, _, terminated, _, info = env.step(action)
    assert not terminated and not info["fell"]
    moved = env.base_pose()[:2] - start[:2]
    backward = -np.array([math.cos(start[2]), math.sin(start[2])])
    assert float(moved @ backward) > 0.25  # the policy tracks ~70-90 % of the command
    assert env.time == pytest.approx(1.5, abs=0.03)  # whole 20 ms policy ticks per 30 fps step
    assert env.controller.policy.base_height_and_tilt(env.data)[0] > 0.7


def test_same_seed_gives_the_same_walk(walking_env):
    env = walking_env
    runs = []
    for _ in range(2):
        obs, _ = env.reset(seed=3)
        action = np.concatenate([obs["agent_pos"][:13], [-0.2, 0.1, 0.2]]).astype(np.float32)
        for _ in range(10):
            obs, *_ = env.step(action)
        runs.append(obs["agent_pos"])
    np.testing.assert_array_equal(runs[0], runs[1])


def test_an_object_put_down_on_the_handover_table_is_a_place_delivery(walking_env):
    env = walking_env
    obs, info = env.reset(seed=0)
    assert info["deliveries"] == [] and not info["is_success"]
    table = env.sample.tables[HANDOVER_TABLE]
    obj = env.scene.objects["surgical_drape"]
    adr = env.model.joint(obj.joint).qposadr[0]
    env.data.qpos[adr : adr + 7] = [*table.center, table.height + obj.cls.rest_height + 0.002, 1, 0, 0, 0]
    env.data.qvel[env.model.joint(obj.joint).dofadr[0] :][:6] = 0.0
    mujoco.mj_forward(env.model, env.data)
    hold = np.concatenate([obs["agent_pos"][:13], [0.0, 0.0, 0.0]]).astype(np.float32)
    for _ in range(20):
        _, _, _, _, info = env.step(hold)
    assert info["deliveries"][0][:2] == ("surgical_drape", "place")
    assert info["check"]["delivered"] == ("surgical_drape",) and not info["is_success"]


def test_bad_workflow_settings_are_one_line_errors():
    with pytest.raises(ConfigError, match=r"env\.base='hovering'"):
        WorkflowEnv(base="hovering")  # type: ignore[arg-type]
    with pytest.raises(ConfigError, match=r"env\.procedure='appendectomy'"):
        WorkflowEnv(procedure="appendectomy")
