"""The policy layer's errors (one line each, naming the bad field or file)."""

from __future__ import annotations

from roboassist_vla.errors import AssetFileError, FieldValueError


class PolicyError(Exception):
    """Base of every error of the action experts and their training."""


class PolicyConfigError(PolicyError, FieldValueError):
    """A policy or training field has an unusable value."""


class CheckpointError(PolicyError, AssetFileError):
    """A checkpoint file is missing or corrupt."""

    kind = "checkpoint"
