"""Typed errors of the safety layers.

Every error builds its own one-line message that names the offending field, so
a log line or a CLI failure points straight at the bad value.
"""

from __future__ import annotations


class SafetyError(Exception):
    """Base class of every error raised by :mod:`roboassist_vla.safety`."""


class InvalidConfigError(SafetyError):
    """A configuration field violates its stated requirement."""

    def __init__(self, owner: str, field: str, value: object, requirement: str) -> None:
        self.owner = owner
        self.field = field
        self.value = value
        self.requirement = requirement
        super().__init__(f"{owner}.{field} = {value!r}: must be {requirement}")


class InvalidGeometryError(SafetyError):
    """A shape of the protected region or a body capsule is malformed."""

    def __init__(self, shape: str, field: str, value: object, requirement: str) -> None:
        self.shape = shape
        self.field = field
        self.value = value
        self.requirement = requirement
        super().__init__(f"{shape}.{field} = {value!r}: must be {requirement}")


class InvalidSignalError(SafetyError):
    """A runtime input (proprioception array, frames, timestamp) has the wrong shape or type."""

    def __init__(self, signal: str, problem: str) -> None:
        self.signal = signal
        self.problem = problem
        super().__init__(f"{signal}: {problem}")


class InvalidCommandError(SafetyError):
    """A motion command is malformed (wrong shape, non-finite value, conflicting fields)."""

    def __init__(self, field: str, problem: str) -> None:
        self.field = field
        self.problem = problem
        super().__init__(f"MotionCommand.{field}: {problem}")


class MonitorBusyError(SafetyError):
    """A synchronous assessment was requested while the asynchronous backend has a request in flight."""

    def __init__(self, backend: str) -> None:
        self.backend = backend
        super().__init__(f"{backend}: a request is already in flight; poll() it or wait for its timeout")
