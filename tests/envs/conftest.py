import pytest

import roboassist_vla.envs  # noqa: F401  (registers the gym ids; chooses MUJOCO_GL first)
from roboassist_vla.envs.tasks import GraspEnv, HandoverEnv, PlaceEnv


@pytest.fixture(scope="module")
def grasp_env():
    env = GraspEnv(object_class="bottle", distractors=False, obs_type="state")
    yield env
    env.close()


@pytest.fixture(scope="module")
def place_env():
    env = PlaceEnv(obs_type="state")
    yield env
    env.close()


@pytest.fixture(scope="module")
def handover_env():
    env = HandoverEnv(obs_type="state")
    yield env
    env.close()
