"""Whole-body control of the G1: RL locomotion (ONNX), arm IK (mink), hands, navigation.

Module map (one concept per file):

* :mod:`.locomotion_assets` - fetch the ONNX policy and its interface from the holosoma-inference wheel.
* :mod:`.locomotion_policy` - observation assembly, 50 Hz inference, joint PD, fall detection.
* :mod:`.whole_body_controller` - one control tick of the walking G1: legs from the policy, upper body
  and hands from manipulation targets, the safety regulator hook on the base velocity.
* :mod:`.fixed_base_controller` - the same command and tick report for scenes that hold the pelvis
  (per-skill tasks): joint PD (:mod:`.joint_pd`) on all 29 body joints. These two (with
  :mod:`.hand_servos` for the hands) are the only writers of ``data.ctrl``.
* :mod:`.robot_frame` - the frame targets are stated in: at the pelvis, gravity-aligned.
* :mod:`.arm_ik` - palm-site IK (mink) with residual check.
* :mod:`.obstacle_limit` - keep forearms/hands a margin from the table tops (an IK limit).
* :mod:`.cartesian_arm` - rate-limited world-fixed palm goals, IK every tick (teleop / scripted experts).
* :mod:`.hand_control` - Inspire hand presets and grasp detection.
* :mod:`.navigation` - closed-loop walk to a planar goal pose.
* :mod:`.path_planner` - shortest clear path around convex footprints (tables, protected regions).
"""

from roboassist_vla.control.arm_ik import ArmIK, ArmIKConfig, IKResult, PalmTarget
from roboassist_vla.control.cartesian_arm import CartesianArmConfig, CartesianArmController
from roboassist_vla.control.exceptions import (
    ControlConfigError,
    ControlError,
    NavigationFailed,
    PolicyAssetError,
    RobotFell,
    UnreachableTarget,
)
from roboassist_vla.control.fixed_base_controller import FixedBaseController
from roboassist_vla.control.hand_control import OPEN, PINCH, POWER_GRASP, HandController, HandPreset
from roboassist_vla.control.hand_servos import HandServos
from roboassist_vla.control.joint_pd import JointPD, PDGains
from roboassist_vla.control.locomotion_policy import (
    STAND_STILL,
    LocomotionConfig,
    LocomotionPolicy,
    VelocityCommand,
)
from roboassist_vla.control.navigation import NavigationConfig, NavigationResult, PathFollower, Pose2D, go_to
from roboassist_vla.control.path_planner import Footprint, PathPlannerConfig, plan_path
from roboassist_vla.control.robot_frame import heading_frame
from roboassist_vla.control.whole_body_controller import (
    BaseState,
    TickReport,
    VelocityRegulator,
    WholeBodyCommand,
    WholeBodyConfig,
    WholeBodyController,
)

__all__ = [
    "OPEN",
    "PINCH",
    "POWER_GRASP",
    "STAND_STILL",
    "ArmIK",
    "ArmIKConfig",
    "BaseState",
    "CartesianArmConfig",
    "CartesianArmController",
    "ControlConfigError",
    "ControlError",
    "FixedBaseController",
    "Footprint",
    "HandController",
    "HandPreset",
    "HandServos",
    "IKResult",
    "JointPD",
    "LocomotionConfig",
    "LocomotionPolicy",
    "NavigationConfig",
    "NavigationFailed",
    "NavigationResult",
    "PDGains",
    "PalmTarget",
    "PathFollower",
    "PathPlannerConfig",
    "PolicyAssetError",
    "Pose2D",
    "RobotFell",
    "TickReport",
    "UnreachableTarget",
    "VelocityCommand",
    "VelocityRegulator",
    "WholeBodyCommand",
    "WholeBodyConfig",
    "WholeBodyController",
    "go_to",
    "heading_frame",
    "plan_path",
]
