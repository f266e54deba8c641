"""Typed errors of the camera table inventory; each message is one line naming the bad thing."""

from __future__ import annotations

from roboassist_vla.errors import FieldValueError


class InventoryError(Exception):
    """Base class of the errors raised by :mod:`roboassist_vla.perception.table_inventory`."""


class InventoryConfigError(InventoryError, FieldValueError, ValueError):
    """A setting the inventory cannot use (``field``, ``value``): an unknown camera, a missing model."""
