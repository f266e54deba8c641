"""Typed errors of the control layer; each builds a one-line message naming the bad thing."""

from __future__ import annotations

from roboassist_vla.errors import AssetFileError, FieldValueError


class ControlError(Exception):
    """Base class of the errors raised by :mod:`roboassist_vla.control`."""


class PolicyAssetError(ControlError, AssetFileError):
    """The locomotion policy (ONNX, interface file) is missing or unusable (``path``, ``reason``)."""

    kind = "locomotion asset"


class ControlConfigError(ControlError, FieldValueError):
    """A controller configuration field has a value the controller cannot use (``field``, ``value``)."""


class RobotFell(ControlError):  # noqa: N818 (mink-style names: the class says what happened)
    """The robot left the upright envelope (base too low or too tilted): the controller stops.

    Attributes:
        time: simulation time of the detection, s.
        base_height: pelvis height above the floor, m.
        tilt: angle between the pelvis z axis and world +z, rad.
        reason: which limit was crossed.
    """

    def __init__(self, time: float, base_height: float, tilt: float, reason: str) -> None:
        self.time = time
        self.base_height = base_height
        self.tilt = tilt
        self.reason = reason
        super().__init__(
            f"robot fell at t={time:.3f} s: {reason} (base height {base_height:.3f} m, tilt {tilt:.3f} rad)"
        )


class UnreachableTarget(ControlError):  # noqa: N818 (mink-style names: the class says what happened)
    """IK could not bring a frame to its target: the residual after solving exceeds the tolerance.

    Attributes:
        frame: the site that missed its target.
        position_error: remaining position error, m.
        orientation_error: remaining orientation error, rad (NaN when orientation was not asked).
    """

    def __init__(self, frame: str, position_error: float, orientation_error: float, tolerance: str) -> None:
        self.frame = frame
        self.position_error = position_error
        self.orientation_error = orientation_error
        super().__init__(
            f"IK target of {frame} unreachable: residual {position_error * 100:.1f} cm, "
            f"{orientation_error:.3f} rad (tolerance {tolerance})"
        )


class NavigationFailed(ControlError):  # noqa: N818 (mink-style names: the class says what happened)
    """The navigation skill did not reach its goal pose within its time budget."""

    def __init__(
        self, goal: tuple[float, float, float], position_error: float, heading_error: float, time: float
    ):
        self.goal = goal
        self.position_error = position_error
        self.heading_error = heading_error
        super().__init__(
            f"did not reach goal (x={goal[0]:.2f}, y={goal[1]:.2f}, yaw={goal[2]:.2f}) in {time:.1f} s: "
            f"{position_error * 100:.1f} cm, {heading_error:.3f} rad off"
        )
