"""Typed errors of the teleoperators; each builds a one-line message naming the bad thing."""

from __future__ import annotations

from roboassist_vla.errors import FieldValueError


class TeleopError(Exception):
    """Base class of the errors raised by :mod:`roboassist_vla.teleoperators`."""


class TeleopConfigError(TeleopError, FieldValueError):
    """A teleoperator configuration field (or command key) has a value that cannot be used."""


class TeleopDeviceError(TeleopError):
    """The input device (or the library that reads it) is not available here."""
