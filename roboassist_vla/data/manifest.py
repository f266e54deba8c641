"""Per-file checksums of a recorded dataset, written by the recorder at save time.

``meta/roboassist_manifest.json`` maps every file of the dataset (relative POSIX path) to its size
(bytes) and SHA-256, as they were when the last episode was saved. Parquet and MP4 carry no checksum
of their content, so this is what lets :mod:`roboassist_vla.data.verify` tell a file changed on disk
from one that was written that way. A save re-hashes only the files whose size or modification time
changed since the previous manifest, so an episode costs its own new files, not the whole dataset.
An episode's own files (data, videos, episode metadata) are never re-hashed once listed: each save
writes new ones, so a change to an old one is corruption, which a re-hash would bless.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import Any

MANIFEST = Path("meta") / "roboassist_manifest.json"
_CHUNK = 1 << 20
EPISODE_FILES = ("data/", "videos/", "meta/episodes/")


def file_digest(path: Path) -> tuple[int, str]:
    """(size in bytes, SHA-256 hex) of ``path``."""
    digest = hashlib.sha256()
    size = 0
    with path.open("rb") as f:
        while block := f.read(_CHUNK):
            digest.update(block)
            size += len(block)
    return size, digest.hexdigest()


def read_manifest(root: Path) -> dict[str, dict[str, Any]] | None:
    """The manifest's file table, or None when there is none or it cannot be read."""
    try:
        data = json.loads((Path(root) / MANIFEST).read_text())
        files = data["files"]
    except (OSError, ValueError, KeyError, TypeError):
        return None
    return files if isinstance(files, dict) else None


def dataset_files(root: Path) -> list[str]:
    """Every file of the dataset except the manifest itself, as sorted relative POSIX paths."""
    root = Path(root)
    return sorted(p.relative_to(root).as_posix() for p in root.rglob("*") if p.is_file() and
                  p.relative_to(root) != MANIFEST)  # fmt: skip


def write_manifest(root: Path, files: list[str] | None = None) -> dict[str, dict[str, Any]]:
    """Write the manifest of ``files`` (default: :func:`dataset_files`) atomically; returns its table.

    A file whose size and modification time equal the previous manifest's keeps its checksum, and
    so does every episode file (:data:`EPISODE_FILES`) the previous manifest lists.
    """
    root = Path(root)
    previous = read_manifest(root) or {}
    table: dict[str, dict[str, Any]] = {}
    for rel in dataset_files(root) if files is None else files:
        stat = (root / rel).stat()
        old = previous.get(rel)
        unchanged = old is not None and (old.get("size"), old.get("mtime_ns")) == (
            stat.st_size,
            stat.st_mtime_ns,
        )
        if old is not None and (unchanged or rel.startswith(EPISODE_FILES)):
            table[rel] = old
            continue
        size, digest = file_digest(root / rel)
        table[rel] = {"size": size, "sha256": digest, "mtime_ns": stat.st_mtime_ns}
    path = root / MANIFEST
    tmp = path.with_suffix(".json.tmp")
    with tmp.open("w") as f:
        json.dump({"algorithm": "sha256", "files": table}, f, indent=0, sort_keys=True)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)  # a kill leaves the old manifest or the new one, never half of one
    return table
