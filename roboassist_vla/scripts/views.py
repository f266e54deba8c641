"""`roboassist views`: pictures of a task's scene from the global, head and wrist cameras.

    roboassist views --task=grasp_syringe --seed=0 --width=640 --height=480 --output_dir=docs/images

Resets the task's environment at ``seed`` (the same seed gives the same picture) and writes one PNG
per camera, ``<task>_<camera>.png``, plus ``<task>_views.png`` (all cameras side by side).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from roboassist_vla.scripts.checks import output_dir, parse_config
from roboassist_vla.sim.exceptions import ConfigError


@dataclass
class ViewsConfig:
    # A task of `gym_roboassist/<task>` (grasp_<object>, place, handover, workflow).
    task: str = "grasp_bottle"
    seed: int = 0
    # Pixels of every picture.
    width: int = 640
    height: int = 480
    cameras: tuple[str, ...] = ("global", "head", "wrist")
    output_dir: Path = Path("outputs/views")


def main(argv: Sequence[str] | None = None) -> int:
    cfg = parse_config(ViewsConfig, argv, prog="roboassist views")
    output_dir("output_dir", cfg.output_dir)
    import cv2
    import gymnasium as gym
    import numpy as np

    from roboassist_vla.envs.registration import TASKS, gym_id, register_envs
    from roboassist_vla.scripts.demo import contact_sheet

    if cfg.task not in TASKS:
        raise ConfigError("views.task", cfg.task, f"one of {list(TASKS)}")
    register_envs()
    env = gym.make(
        gym_id(cfg.task), obs_type="pixels_agent_pos", cameras=cfg.cameras,
        observation_width=cfg.width, observation_height=cfg.height,
    ).unwrapped  # fmt: skip
    try:
        obs, _ = env.reset(seed=cfg.seed)
    finally:
        env.close()
    out = cfg.output_dir
    out.mkdir(parents=True, exist_ok=True)
    images = [np.asarray(obs["pixels"][camera]) for camera in cfg.cameras]
    for camera, rgb in zip(cfg.cameras, images, strict=True):
        path = out / f"{cfg.task}_{camera}.png"
        cv2.imwrite(str(path), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
        print(f"wrote {path}")
    sheet = out / f"{cfg.task}_views.png"
    cv2.imwrite(str(sheet), cv2.cvtColor(contact_sheet(images, columns=len(images)), cv2.COLOR_RGB2BGR))
    print(f"wrote {sheet}")
    return 0
