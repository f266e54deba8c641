"""The evaluation layer's errors (one line each, naming the bad field or folder)."""

from __future__ import annotations

from roboassist_vla.errors import FieldValueError


class EvalError(Exception):
    """Base of every error of the experiment suites."""


class EvalConfigError(EvalError, FieldValueError):
    """An eval field has an unusable value (an unknown suite, a count below 1, a folder holding
    another configuration's rows)."""
