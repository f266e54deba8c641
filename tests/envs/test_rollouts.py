"""Scripted rollouts under full dynamics: the success predicates fire from physics, not from setup.

The scripts are deliberately crude (joint-space interpolation and a small damped-least-squares IK
for the palm position), standing in for the experts that come later.
"""

import mujoco
import numpy as np

from roboassist_vla.envs.layout import ActionLayout

_INDEX = {name: i for i, name in enumerate(ActionLayout("right").action_names())}
WRIST_ROLL = _INDEX["right_wrist_roll_joint"]
SHOULDER_PITCH = _INDEX["right_shoulder_pitch_joint"]


def palm_up_ik(env, target: np.ndarray, q0: np.ndarray, iters: int = 60) -> np.ndarray:
    """Right-arm joint angles putting the grasp site at ``target`` (m) with the palm facing up."""
    m = env.model
    joints = [m.joint(j).id for j in env.layout.arm_joints()]
    qadr, dadr = m.jnt_qposadr[joints], m.jnt_dofadr[joints]
    lo, hi = m.jnt_range[joints].T
    data = mujoco.MjData(m)
    data.qpos[:], data.mocap_pos[:], data.mocap_quat[:] = (
        env.data.qpos,
        env.data.mocap_pos,
        env.data.mocap_quat,
    )
    site, palm = m.site("right_hand_grasp_site").id, m.geom("right_hand_palm_geom").id
    jac_p, jac_r = np.zeros((3, m.nv)), np.zeros((3, m.nv))
    q = q0.copy()
    for _ in range(iters):
        data.qpos[qadr] = q
        mujoco.mj_kinematics(m, data)
        mujoco.mj_comPos(m, data)
        tilt = np.cross(data.geom_xmat[palm].reshape(3, 3)[:, 1], [0.0, 0.0, 1.0])
        mujoco.mj_jacSite(m, data, jac_p, jac_r, site)
        jac = np.vstack([jac_p[:, dadr], 0.3 * jac_r[:, dadr]])
        err = np.concatenate([target - data.site_xpos[site], 0.3 * tilt])
        q = np.clip(q + jac.T @ np.linalg.solve(jac @ jac.T + 1e-3 * np.eye(6), err), lo, hi)
    return q


def test_tipping_the_palm_places_the_gauze_in_the_target_area(place_env):
    obs, _ = place_env.reset(seed=0)
    start = obs["agent_pos"].copy()
    for _ in range(30):  # holding still: the gauze stays on the palm, no success
        obs, _, terminated, _, info = place_env.step(start)
        assert not terminated and not info["check"]["released"]
    for k in range(100):
        action = start.copy()
        action[WRIST_ROLL] -= 1.2 * min(k / 30, 1.0)  # roll the palm over: the gauze slides off
        action[SHOULDER_PITCH] -= 0.4 * min(max(k - 40, 0) / 30, 1.0)  # and lift the hand clear
        obs, reward, terminated, _, info = place_env.step(action)
        if terminated:
            break
    assert terminated and reward == 1.0 and info["is_success"]
