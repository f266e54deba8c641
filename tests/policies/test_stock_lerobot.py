"""Stock LeRobot tools find our policy and env through the plugin distributions, without flags."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]

PROBE = """
from lerobot.utils.import_utils import register_third_party_plugins
register_third_party_plugins()
from lerobot.configs import PreTrainedConfig
from lerobot.envs.configs import EnvConfig
from lerobot.policies.factory import get_policy_class
policies = sorted(set(PreTrainedConfig.get_known_choices()) & {"roboassist_expert"})
envs = sorted(set(EnvConfig.get_known_choices()) & {"roboassist"})
print(policies, envs, get_policy_class("roboassist_expert").__name__)
"""


def test_lerobot_plugin_discovery_registers_policy_and_env(tmp_path):
    # What `pip install -e ./plugins/lerobot_{policy,env}_roboassist` leaves behind: dist-infos naming the
    # distributions (lerobot imports installed distributions named lerobot_policy_* / lerobot_env_*).
    site = tmp_path / "site"
    paths = [str(site)]
    for dist in ("lerobot_policy_roboassist", "lerobot_env_roboassist"):
        info = site / f"{dist}-0.1.0.dist-info"
        info.mkdir(parents=True)
        (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {dist}\nVersion: 0.1.0\n")
        paths.append(str(REPO / "plugins" / dist))
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(paths)}
    cmd = [sys.executable, "-c", PROBE]
    out = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    assert (
        out.stdout.strip().splitlines()[-1] == "['roboassist_expert'] ['roboassist'] RoboAssistExpertPolicy"
    )


def test_lerobot_rollout_runs_a_shipped_expert_on_the_simulated_robot():
    # lerobot-rollout routes only `<motor>.pos` / `.vel` robot features to the policy, and on shutdown
    # sends the observed `.pos` values back as an action: both need the robot's motor names.
    weights = REPO / "roboassist_vla" / "policies" / "weights" / "grasp_bottle"
    cmd = [str(Path(sys.executable).parent / "lerobot-rollout"), "--robot.type=roboassist_sim_g1",
           "--robot.task=grasp_bottle", "--robot.seed=1000", "--robot.camera_names=global,head,wrist",
           f"--policy.path={weights}", "--strategy.type=base", "--duration=2", "--device=cpu",
           "--play_sounds=false"]  # fmt: skip
    env = {**os.environ, "PYTHONPATH": str(REPO), "HF_HUB_OFFLINE": "1"}
    out = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=300)
    log = out.stdout + out.stderr
    assert out.returncode == 0, log[-3000:]
    assert "Rollout finished" in log and "Traceback" not in log
    assert "Could not return to initial position" not in log, log[-2000:]
