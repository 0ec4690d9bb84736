"""Chunk addressing: integer keys on a grid per level, exact at any planet size."""

from __future__ import annotations

from collections.abc import Sequence
from itertools import chain

import numpy as np

CHUNK_CELLS = 16  # marching-cubes cells per chunk edge, at every level

# A chunk key: (level, x, y, z), a cube of CHUNK_CELLS**3 cells, each 2**level voxels wide, covering
# voxel lattice coordinates [x*s, (x+1)*s) on each axis, where s = CHUNK_CELLS << level. The fields are
# Python ints, so they never overflow. A plain tuple rather than a named one: the cycle collector
# untracks a tuple of ints at its first pass, but tracks a tuple subclass for as long as it lives, and
# plans, masks and stores hold tens of thousands of keys that its younger passes would scan again
# and again, stopping the main thread for milliseconds.
ChunkKey = tuple[int, int, int, int]


def chunk_step(key: ChunkKey) -> int:
    """Voxels between neighbouring samples of the chunk."""
    return 1 << key[0]


def chunk_size(key: ChunkKey) -> int:
    """Edge of the chunk in voxels."""
    return CHUNK_CELLS << key[0]


def chunk_origin(key: ChunkKey) -> tuple[int, int, int]:
    """Lattice coordinates (in level-0 voxels) of the chunk's minimum corner."""
    level, x, y, z = key
    s = CHUNK_CELLS << level
    return (x * s, y * s, z * s)


def chunk_origin_array(key: ChunkKey) -> np.ndarray:
    return np.array(chunk_origin(key), dtype=np.int64)


def is_chunk_key(key) -> bool:
    """Whether `key` is a (level, x, y, z) tuple of ints with a level the generators take (0..30)."""
    return (isinstance(key, tuple) and len(key) == 4 and all(type(v) is int for v in key)
            and 0 <= key[0] <= 30)


def key_array(keys) -> np.ndarray:
    """Keys as an int64 (n, 4) array of (level, x, y, z). np.fromiter over the flattened fields, since
    np.array(keys) inspects each tuple as a sequence, many times slower, and a plan's new keys are
    converted every time the look-ahead forecasts one."""
    keys = list(keys)
    return np.fromiter(chain.from_iterable(keys), np.int64, 4 * len(keys)).reshape(-1, 4)


# A chunk's six faces as (axis, side): side 0 is the low face (-axis), side 1 the high face (+axis).
FACES = tuple((axis, side) for axis in range(3) for side in (0, 1))


def face_bit(axis: int, side: int) -> int:
    """The face's bit in a transition mask (lod.transition_masks; both backends read it)."""
    return 1 << (2 * axis + side)


def face_axes(axis: int) -> tuple[int, int]:
    """The two axes along a face whose normal is `axis` (and of an edge along it), in increasing order."""
    u, v = (a for a in range(3) if a != axis)
    return u, v


# A transition mask (lod.transition_masks) carries more than the six transition faces: where a
# neighbour of the same level will move the vertices it shares with the chunk exactly as the chunk
# does (it has the same transition faces wherever a shared vertex could feel one), the chunk may move
# them too. Bits 6..11: per face, the neighbour across it agrees; bits 12..23: per chunk edge, the
# three chunks around it agree. Both backends read them (secondary positions, reference_transvoxel.py).
TRANSITION_FACE_BITS = 0x3F
AGREE_FACE_SHIFT, AGREE_EDGE_SHIFT = 6, 12
MASK_BITS = 24


def agree_face_bit(axis: int, side: int) -> int:
    """The bit that says the same-level neighbour across face (axis, side) moves shared vertices alike."""
    return 1 << (AGREE_FACE_SHIFT + 2 * axis + side)


def agree_edge_bit(axis: int, side_u: int, side_v: int) -> int:
    """The bit for the chunk edge along `axis` on the sides (side_u, side_v) of face_axes(axis)."""
    return 1 << (AGREE_EDGE_SHIFT + 4 * axis + side_u + 2 * side_v)


def chunk_boxes(keys: Sequence[ChunkKey], voxel_size: float) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi) float64 [m, 3]: the planet-space box of each chunk's samples, its one-sample apron included."""
    arr = key_array(keys)
    step = np.left_shift(1, arr[:, 0]).astype(np.float64)
    origin = arr[:, 1:].astype(np.float64) * (CHUNK_CELLS * step)[:, None]
    lo = (origin - step[:, None]) * voxel_size
    hi = (origin + (CHUNK_CELLS + 1) * step[:, None]) * voxel_size
    return lo, hi
