"""Operating-room benchmark: env steps per second and ms per rendered observation.

Run: ``.venv/bin/python bench/scene.py [--steps N] [--save-images DIR]``. For the grasp env and the
workflow env it measures, on this machine's CPU: a state-only step (physics + PD, no rendering), a
full step with all three cameras (global, head, wrist) at the training resolution (96x96 default),
the same at the nominal 640x480, and the cost of one rendered camera image. The real-time factor
is simulated time per wall-clock second at 30 fps control (>= 1 means recording keeps up with the
cameras' 30 fps).
``--save-images DIR`` also writes 640x480 PNGs of the handover scene from the global, head and
wrist cameras (the pictures for the docs).
"""

from __future__ import annotations

import argparse
import platform
import time
from pathlib import Path

import numpy as np

import roboassist_vla.envs  # noqa: F401  (GL backend first, then gym ids)
from roboassist_vla.envs.tasks import GraspEnv, HandoverEnv
from roboassist_vla.envs.workflow import WorkflowEnv


def _hold_action(env, obs) -> np.ndarray:
    action = np.zeros(env.action_space.shape, np.float32)
    action[: 13 * len(env.layout.sides)] = obs["agent_pos"][: 13 * len(env.layout.sides)]
    return action


def _time_steps(env, steps: int) -> float:
    """Seconds per env step, after one warm-up step."""
    obs, _ = env.reset(seed=0)
    action = _hold_action(env, obs)
    env.step(action)
    start = time.perf_counter()
    for _ in range(steps):
        env.step(action)
    return (time.perf_counter() - start) / steps


def _time_render(env, steps: int) -> float:
    """Seconds per rendered camera image (the observation's cameras in turn)."""
    env._observation()
    start = time.perf_counter()
    for _ in range(steps):
        env._observation()
    return (time.perf_counter() - start) / (steps * len(env.cameras))


def save_images(folder: Path) -> list[Path]:
    """PNGs of the handover task 2 s in (surgeon's hand out, robot holding the gauze), one per camera."""
    from PIL import Image

    folder.mkdir(parents=True, exist_ok=True)
    env = HandoverEnv(observation_width=640, observation_height=480)
    try:
        obs, _ = env.reset(seed=0)
        hold = obs["agent_pos"]
        for _ in range(60):
            obs, *_ = env.step(hold)
        paths = []
        for camera, image in obs["pixels"].items():
            paths.append(folder / f"operating_room_{camera}.png")
            Image.fromarray(image).save(paths[-1])
        return paths
    finally:
        env.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--steps", type=int, default=60)
    parser.add_argument("--save-images", type=Path, default=None)
    args = parser.parse_args()
    if args.save_images is not None:
        for path in save_images(args.save_images):
            print(f"wrote {path}")
    print(f"# {platform.processor() or platform.machine()}, python {platform.python_version()}")
    print(f"{'env':<10} {'obs':<16} {'steps/s':>8} {'ms/step':>8} {'ms/image':>9} {'x real time':>12}")
    for name, make in (
        ("grasp", lambda **k: GraspEnv(object_class="bottle", **k)),
        ("workflow", WorkflowEnv),
    ):
        for label, kwargs in (
            ("state", {"obs_type": "state"}),
            ("3 cams 96x96", {"observation_width": 96, "observation_height": 96}),
            ("3 cams 640x480", {"observation_width": 640, "observation_height": 480}),
        ):
            env = make(**kwargs)
            try:
                per_step = _time_steps(env, args.steps)
                per_image = (
                    _time_render(env, max(5, args.steps // 4)) if kwargs.get("obs_type") != "state" else 0.0
                )
            finally:
                env.close()
            factor = env.control_dt / per_step
            image = f"{per_image * 1e3:9.2f}" if per_image else f"{'-':>9}"
            print(f"{name:<10} {label:<16} {1 / per_step:8.1f} {per_step * 1e3:8.2f} {image} {factor:12.2f}")


if __name__ == "__main__":
    main()
