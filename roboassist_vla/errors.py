"""Error shapes shared by the packages' typed errors: each message is one line naming the bad thing.

Every package keeps its own error family (``SimError``, ``ControlError``, ...) so callers can catch
one layer's failures; the classes here only give the common shapes their constructors and messages.
"""

from __future__ import annotations

from pathlib import Path
from typing import ClassVar


class AssetFileError(Exception):
    """A file the project needs is missing, corrupt or unusable.

    Attributes:
        path: the file at fault.
        reason: what is wrong with it, in a few words.
    """

    kind: ClassVar[str] = "asset"  # the message's first word(s)

    def __init__(self, path: Path | str, reason: str) -> None:
        self.path = Path(path)
        self.reason = reason
        super().__init__(f"{self.kind} {self.path}: {reason}")


class FieldValueError(Exception):
    """A configuration field has a value that cannot be used; the message names the field."""

    def __init__(self, field: str, value: object, expected: str) -> None:
        self.field = field
        self.value = value
        super().__init__(f"{field}={value!r}: expected {expected}")


class UsageError(Exception):
    """A command line that cannot run as written (unknown flag or subcommand); the CLI exits 2."""

    def __init__(self, problem: str) -> None:
        self.problem = problem
        super().__init__(problem)


class ConfigFileError(AssetFileError):
    """A ``--config_path`` file that is missing, unreadable or not a YAML mapping of flags."""

    kind: ClassVar[str] = "config file"


class PathFieldError(FieldValueError):
    """A path flag (input dataset, output folder) that cannot be used; checked before any work."""


# Packages whose exception classes are the project's own errors: the CLI prints their one line.
PROJECT_PACKAGES = ("roboassist_vla", "lerobot_robot_roboassist")
# Readers of recorded data (Parquet, video): their errors mean a damaged file, not a bug of ours.
DATA_READER_PACKAGES = ("pyarrow", "av", "torchcodec")


def is_project_error(err: BaseException) -> bool:
    """True when ``err`` is an instance of an exception class defined in one of our packages.

    Read from the class's module, so every family (sim, data, planner, control, safety, policy,
    eval, ...) counts, including families added later, without this module importing any of them.
    """
    return any(cls.__module__.split(".")[0] in PROJECT_PACKAGES for cls in type(err).__mro__)


def is_data_reader_error(err: BaseException) -> bool:
    """True when ``err`` comes from a Parquet or video reader (a damaged file the checks missed)."""
    return any(cls.__module__.split(".")[0] in DATA_READER_PACKAGES for cls in type(err).__mro__)
