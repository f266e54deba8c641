"""RGB frames → PNG data URLs for the OpenAI ``image_url`` content part (stdlib only).

A minimal PNG writer (8-bit RGB, no interlace, filter type 0 on every row, zlib level 6), so the
VLM backend needs no imaging library. PNG is lossless: the model sees exactly the rendered pixels.
"""

from __future__ import annotations

import base64
import struct
import zlib

import numpy as np

from roboassist_vla.safety.exceptions import InvalidSignalError

_PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def encode_png(rgb: np.ndarray) -> bytes:
    """Encode an H×W×3 uint8 RGB image as PNG bytes."""
    if not (
        rgb.dtype == np.uint8
        and rgb.ndim == 3
        and rgb.shape[2] == 3
        and rgb.shape[0] > 0
        and rgb.shape[1] > 0
    ):
        raise InvalidSignalError("image", f"expected non-empty H×W×3 uint8, got {rgb.shape} {rgb.dtype}")
    height, width = rgb.shape[:2]
    # Each scanline is prefixed by its filter-type byte (0 = none).
    rows = np.concatenate(
        [np.zeros((height, 1), np.uint8), np.ascontiguousarray(rgb).reshape(height, width * 3)], axis=1
    )
    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return (
        _PNG_SIGNATURE
        + _chunk(b"IHDR", header)
        + _chunk(b"IDAT", zlib.compress(rows.tobytes(), 6))
        + _chunk(b"IEND", b"")
    )


def png_data_url(rgb: np.ndarray) -> str:
    """``data:image/png;base64,...`` for an H×W×3 uint8 RGB image."""
    return "data:image/png;base64," + base64.b64encode(encode_png(rgb)).decode("ascii")
