"""Typed errors of demonstration recording; each message is one line naming the bad thing."""

from __future__ import annotations

from pathlib import Path


class DataError(Exception):
    """Base class of the errors raised by :mod:`roboassist_vla.data`."""


class InvalidFeatureError(DataError):
    def __init__(self, feature: str, value: object, expected: str) -> None:
        self.feature = feature
        super().__init__(f"{feature}={value!r}: expected {expected}")


class DatasetExistsError(DataError):
    def __init__(self, root: Path) -> None:
        self.root = root
        super().__init__(
            f"dataset {root} already exists: pass --resume=true to append, or choose another root"
        )


class FeatureMismatchError(DataError):
    def __init__(self, root: Path, feature: str) -> None:
        self.root = root
        self.feature = feature
        super().__init__(f"dataset {root} was recorded with other features: {feature}")
