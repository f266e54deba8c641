import mujoco
import pytest

import roboassist_vla.sim  # noqa: F401  (chooses MUJOCO_GL before anything renders)
from roboassist_vla.sim.robot import G1Config
from roboassist_vla.sim.stage import StageConfig, build_stage


@pytest.fixture(scope="session")
def stage():
    """The default robot (Inspire hands, decimated meshes) on a fixed base: (model, names)."""
    return build_stage(StageConfig(robot=G1Config(floating_base=False)))


@pytest.fixture
def data(stage):
    model, _ = stage
    d = mujoco.MjData(model)
    mujoco.mj_forward(model, d)
    return d
