"""Whole-body control of the G1: RL locomotion (ONNX), arm IK (mink), hands, navigation.

Module map (one concept per file):

* :mod:`.locomotion_assets` - fetch the ONNX policy and its interface from the holosoma-inference wheel.
* :mod:`.locomotion_policy` - observation assembly, 50 Hz inference, joint PD, fall detection.
* :mod:`.whole_body_controller` - one control tick: legs from the policy, upper body and hands from
  manipulation targets, the safety regulator hook on the base velocity; the only writer of ``data.ctrl``.
* :mod:`.arm_ik` - palm-site IK (mink) with residual check.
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
from roboassist_vla.control.hand_control import OPEN, PINCH, POWER_GRASP, HandController, HandPreset
from roboassist_vla.control.locomotion_policy import (
    STAND_STILL,
    LocomotionConfig,
    LocomotionPolicy,
    VelocityCommand,
)
from roboassist_vla.control.navigation import NavigationConfig, NavigationResult, PathFollower, Pose2D, go_to
from roboassist_vla.control.path_planner import Footprint, PathPlannerConfig, plan_path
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
    "Footprint",
    "HandController",
    "HandPreset",
    "IKResult",
    "LocomotionConfig",
    "LocomotionPolicy",
    "NavigationConfig",
    "NavigationFailed",
    "NavigationResult",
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
    "plan_path",
]
