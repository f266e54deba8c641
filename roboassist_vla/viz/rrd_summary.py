"""Read back what an ``.rrd`` recording holds: rows logged per entity (for tests and reports)."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import rerun as rr


def logged_rows(rrd_path: Path | str) -> Counter[str]:
    """Number of temporal rows logged per entity path (static data excluded)."""
    counts: Counter[str] = Counter()
    for chunk in rr.experimental.RrdReader(rrd_path).stream():
        if not chunk.is_static:
            counts[chunk.entity_path] += chunk.num_rows
    return counts
