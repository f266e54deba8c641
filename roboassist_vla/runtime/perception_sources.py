"""Where the deployment's s_t comes from (``--perception``): a registry of perception sources.

A source is a name and a factory ``(env, standby) -> perception`` whose ``world(objects)`` returns
the :class:`~roboassist_vla.planner.world_state.WorldState` over the procedure's objects:
``privileged`` (everything read from MuJoCo, the ablation) and ``camera`` (object sites from the
camera table inventory and memory M_t; possession, robot place and deliveries still privileged).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from roboassist_vla.control import Pose2D
from roboassist_vla.envs.workflow import WorkflowEnv
from roboassist_vla.runtime.camera_perception import CameraPerception
from roboassist_vla.runtime.privileged_perception import PrivilegedPerception
from roboassist_vla.sim.exceptions import ConfigError

PERCEPTION_SOURCES: dict[str, Callable[[WorkflowEnv, Pose2D], Any]] = {
    "privileged": PrivilegedPerception,
    "camera": CameraPerception,
}


def make_perception(name: str, env: WorkflowEnv, standby: Pose2D) -> Any:
    """The perception ``name`` over ``env``; an unknown name is a one-line ``perception`` error."""
    if name not in PERCEPTION_SOURCES:
        raise ConfigError("perception", name, f"one of {list(PERCEPTION_SOURCES)}")
    return PERCEPTION_SOURCES[name](env, standby)
