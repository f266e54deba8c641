"""Typed errors of the LeRobot robots; each builds a one-line message naming the bad thing."""

from __future__ import annotations

from roboassist_vla.errors import FieldValueError


class RobotError(Exception):
    """Base class of the errors raised by :mod:`roboassist_vla.robots`."""


class RobotConfigError(RobotError, FieldValueError):
    """A robot configuration field, or an action key, has a value the robot cannot use."""
