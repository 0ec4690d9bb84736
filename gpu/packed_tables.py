"""How the derived triangle tables are stored in gpu/derived_tables.py: one signed byte an entry,
zlib-compressed, in base64. tools/derive_tables.py encodes; mc_tables.py and transvoxel_tables.py
decode on first use."""

from __future__ import annotations

import base64
import zlib

import numpy as np


def encode(array: np.ndarray) -> str:
    """The array's entries (each in -128..127) as compressed signed bytes in base64."""
    assert array.min() >= -128 and array.max() <= 127
    return base64.b64encode(zlib.compress(np.asarray(array, dtype=np.int8).tobytes(), 9)).decode("ascii")


def decode(text: str, shape: tuple[int, ...]) -> np.ndarray:
    """An int32 array of `shape` from encode()'s text (read-only, as the derived tables are)."""
    raw = zlib.decompress(base64.b64decode(text))
    out = np.frombuffer(raw, dtype=np.int8).astype(np.int32).reshape(shape)
    out.flags.writeable = False
    return out
