"""Named joint configurations of the G1 (radians), applied kinematically for views and tests."""

from __future__ import annotations

from collections.abc import Mapping

import mujoco

from roboassist_vla.sim.exceptions import ConfigError

# Both arms raised in front of the chest at about table height, hands half closed: the pose in
# which the head camera must see both hands.
ARMS_FORWARD: Mapping[str, float] = {
    **{f"{s}_shoulder_pitch_joint": -0.5 for s in ("left", "right")},
    **{f"{s}_elbow_joint": 0.2 for s in ("left", "right")},
    **{
        f"{s}_hand_{f}_proximal_joint": 0.6
        for s in ("left", "right")
        for f in ("index", "middle", "ring", "little")
    },
    **{f"{s}_hand_thumb_yaw_joint": 1.0 for s in ("left", "right")},
}


def blend_poses(start: Mapping[str, float], end: Mapping[str, float], alpha: float) -> dict[str, float]:
    """Linear blend ``(1 - alpha) * start + alpha * end`` per joint; a joint missing from one side
    is taken at 0 rad there (the G1's zero pose)."""
    joints = set(start) | set(end)
    return {j: (1.0 - alpha) * start.get(j, 0.0) + alpha * end.get(j, 0.0) for j in joints}


def apply_pose(model: mujoco.MjModel, data: mujoco.MjData, pose: Mapping[str, float]) -> None:
    """Set joint positions of ``pose`` (joints absent from the model are an error) and run forward
    kinematics; coupled hand joints are set from their leaders through the model's equalities."""
    for joint, angle in pose.items():
        joint_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, joint)
        if joint_id < 0:
            raise ConfigError("pose", joint, "a joint of the model")
        data.qpos[model.jnt_qposadr[joint_id]] = angle
    _satisfy_joint_couplings(model, data)
    mujoco.mj_forward(model, data)


def _satisfy_joint_couplings(model: mujoco.MjModel, data: mujoco.MjData) -> None:
    """Put each joint-equality follower where its polynomial says (linear term is what we use)."""
    for eq in range(model.neq):
        if model.eq_type[eq] != mujoco.mjtEq.mjEQ_JOINT:
            continue
        follower, leader = model.eq_obj1id[eq], model.eq_obj2id[eq]
        c0, c1 = model.eq_data[eq, 0], model.eq_data[eq, 1]
        data.qpos[model.jnt_qposadr[follower]] = c0 + c1 * data.qpos[model.jnt_qposadr[leader]]
