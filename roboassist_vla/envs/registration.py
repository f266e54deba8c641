"""Gymnasium ids of the tasks, under LeRobot's namespace convention ``gym_<env type>/<task>``.

``gymnasium.make("gym_roboassist/grasp_syringe")`` (or ``.../place``, ``.../handover``,
``.../workflow``) builds the environment; lerobot's ``EnvConfig.gym_id`` is formed the same way from
``--env.type=roboassist --env.task=<task>``.
"""

from __future__ import annotations

import gymnasium as gym

from roboassist_vla.sim.scene.objects import OBJECT_CLASS_NAMES, OBJECT_CLASSES

NAMESPACE = "gym_roboassist"
# Episode lengths in control steps at 30 fps.
EPISODE_STEPS = {"grasp": 240, "place": 240, "handover": 300, "workflow": 9000}


def task_ids() -> dict[str, tuple[str, dict, int]]:
    """Task name -> (entry point, default kwargs, max episode steps)."""
    tasks: dict[str, tuple[str, dict, int]] = {
        f"grasp_{name}": (
            "roboassist_vla.envs.tasks:GraspEnv",
            {"object_class": name},
            EPISODE_STEPS["grasp"],
        )
        for name in OBJECT_CLASS_NAMES
    }
    tasks["place"] = ("roboassist_vla.envs.tasks:PlaceEnv", {}, EPISODE_STEPS["place"])
    tasks["handover"] = ("roboassist_vla.envs.tasks:HandoverEnv", {}, EPISODE_STEPS["handover"])
    tasks["workflow"] = ("roboassist_vla.envs.workflow:WorkflowEnv", {}, EPISODE_STEPS["workflow"])
    return tasks


TASKS: tuple[str, ...] = tuple(task_ids())


def task_arms(task: str) -> str:
    """The arms ``task`` drives unless told otherwise: both for the grasp of a two-hand class (the
    aluminium box), the right arm for every other task."""
    cls = OBJECT_CLASSES.get(task.removeprefix("grasp_")) if task.startswith("grasp_") else None
    return "both" if cls is not None and cls.hands == 2 else "right"


def gym_id(task: str) -> str:
    return f"{NAMESPACE}/{task}"


def register_envs() -> None:
    """Register every task with gymnasium (idempotent)."""
    for task, (entry_point, kwargs, steps) in task_ids().items():
        if gym_id(task) not in gym.registry:
            gym.register(gym_id(task), entry_point=entry_point, kwargs=kwargs, max_episode_steps=steps,
                         disable_env_checker=True)  # fmt: skip
