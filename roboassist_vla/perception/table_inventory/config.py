"""Settings of the camera table inventory: which cameras, at which size, which model, how sure.

The classifier is trained at the size it runs at (its card records it): the features of a far blob
depend on the pixel footprint, so a different size wants a model trained at that size.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from roboassist_vla.perception.table_inventory.classifier import DEFAULT_MODEL
from roboassist_vla.perception.table_inventory.exceptions import InventoryConfigError
from roboassist_vla.perception.table_inventory.inventory import MIN_CONFIDENCE

DEFAULT_CAMERAS = ("head", "global")


@dataclass
class InventoryConfig:
    """Cameras rendered per inventory update, their size (pixels), the forest, the vote share a
    detection needs."""

    cameras: tuple[str, ...] = DEFAULT_CAMERAS
    # The paper's stream size: at 320 x 240 the global camera, 4-5 m from the tables, misses the flat
    # instrument and the syringe about half the time where it alone sees them.
    width: int = 640
    height: int = 480
    model: Path = field(default_factory=lambda: DEFAULT_MODEL)
    min_confidence: float = MIN_CONFIDENCE
    # Classify blobs among the objects known to be in the room only (the procedure's prepared items):
    # an unusual view of one (a gauze propped on its edge) is not taken for an absent class.
    known_objects_only: bool = True

    def __post_init__(self) -> None:
        if not self.cameras:
            raise InventoryConfigError("perception.cameras", self.cameras, "at least one camera name")
        if not 0.0 <= self.min_confidence <= 1.0:
            raise InventoryConfigError("perception.min_confidence", self.min_confidence, "in [0, 1]")
