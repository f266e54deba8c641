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
