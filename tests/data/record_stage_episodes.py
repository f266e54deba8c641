"""Records kinematic arm-motion episodes of the G1 stage into a dataset; run as a subprocess by
the crash-safety tests (so that it can be killed for real). Prints `saved <index>` per episode.

usage: record_stage_episodes.py ROOT EPISODES FRAMES [--slow-after N] [--resume]
"""

import sys
import time

import mujoco
import numpy as np

import roboassist_vla.sim  # noqa: F401  (GL backend before mujoco)
from roboassist_vla.data.episode_log import EpisodeInfo
from roboassist_vla.data.features import dataset_features, image_key
from roboassist_vla.data.recorder import DatasetRecorder
from roboassist_vla.sim.poses import ARMS_FORWARD, apply_pose, blend_poses
from roboassist_vla.sim.rendering import CameraRenderer, RenderConfig
from roboassist_vla.sim.robot import RIGHT_ARM_JOINTS, G1Config
from roboassist_vla.sim.stage import StageConfig, build_stage

HEIGHT, WIDTH, FPS = 32, 32, 10


def features():
    return dataset_features(RIGHT_ARM_JOINTS, RIGHT_ARM_JOINTS, ["head"], HEIGHT, WIDTH)


def main() -> None:
    root, episodes, frames = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    slow_after = int(sys.argv[sys.argv.index("--slow-after") + 1]) if "--slow-after" in sys.argv else None
    model, _ = build_stage(StageConfig(robot=G1Config(floating_base=False)))
    data = mujoco.MjData(model)
    qadr = [model.joint(j).qposadr[0] for j in RIGHT_ARM_JOINTS]
    with (
        CameraRenderer(model, RenderConfig(width=WIDTH, height=HEIGHT)) as renderer,
        DatasetRecorder("roboassist/test", root, FPS, features(), resume="--resume" in sys.argv) as rec,
    ):
        for _ in range(episodes):
            seed = rec.num_episodes
            rng = np.random.default_rng(seed)
            amplitude = rng.uniform(0.5, 1.0)
            for k in range(frames):
                apply_pose(model, data, blend_poses({}, ARMS_FORWARD, amplitude * k / (frames - 1)))
                q = data.qpos[qadr].astype(np.float32)
                frame = {"observation.state": q, "action": q, image_key("head"): renderer.rgb(data, "head")}
                rec.add_frame(frame, task="raise the arms")
                if slow_after is not None and rec.num_episodes >= slow_after:
                    time.sleep(0.2)  # give the test time to kill us mid-episode
            index = rec.save_episode(EpisodeInfo(seed=seed, source="scripted", success=True))
            print(f"saved {index}", flush=True)


if __name__ == "__main__":
    main()
