import mujoco
import pytest

import roboassist_vla.sim  # noqa: F401  (chooses MUJOCO_GL before anything renders)
from roboassist_vla.sim.scene import build_operating_room


@pytest.fixture(scope="session")
def room():
    """The nominal operating room (no seed): (model, SceneInfo). Tests that mutate the model copy it."""
    return build_operating_room()


@pytest.fixture
def fresh_data(room):
    model, _ = room
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return data
