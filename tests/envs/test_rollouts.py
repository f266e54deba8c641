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


def test_handing_over_onto_the_surgeons_palm_succeeds_inside_the_corridor(handover_env):
    env = handover_env
    obs, _ = env.reset(seed=1)
    start = obs["agent_pos"].copy()
    for _ in range(60):  # 2 s: the surgeon turns and holds the hand out
        obs, _, terminated, _, info = env.step(start)
    assert info["surgeon_phase"] == "receiving" and not terminated
    surgeon_palm = env.data.site(env.scene.surgeon.palm_sites["right"]).xpos.copy()
    above = palm_up_ik(env, surgeon_palm + np.array([0.0, 0.0, 0.07]), start[:7])
    d_min = np.inf
    for k in range(150):
        action = start.copy()
        u = min(k / 40, 1.0)
        action[:7] = (1 - u) * start[:7] + u * above
        action[WRIST_ROLL] = action[WRIST_ROLL] - 1.3 * min(max(k - 50, 0) / 30, 1.0)
        # Then retract: with elliptic friction cones the gauze clings between the two palms until
        # the robot's hand lifts away, as a real handover's release-and-retract does.
        action[SHOULDER_PITCH] -= 0.35 * min(max(k - 85, 0) / 30, 1.0)
        obs, _, terminated, _, info = env.step(action)
        d_min = min(d_min, info["d_min"])
        if terminated:
            break
    assert terminated and info["is_success"]
    assert d_min < 0.0  # the arm did reach into Ω_op, through the corridor, which is allowed
    assert not info["check"]["omega_violation"]
