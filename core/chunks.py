"""Chunk addressing: integer keys on a grid per level, exact at any planet size."""

from __future__ import annotations

from itertools import chain
from typing import NamedTuple

import numpy as np

from .settings import CHUNK_CELLS


class ChunkKey(NamedTuple):
    """A cube of CHUNK_CELLS**3 cells, each 2**level voxels wide.

    Chunk (level, x, y, z) covers voxel lattice coordinates [x*s, (x+1)*s) on each axis, where
    s = CHUNK_CELLS << level. Keys are Python ints, so they never overflow.
    """

    level: int
    x: int
    y: int
    z: int

    @property
    def step(self) -> int:
        """Voxels between neighbouring samples of this chunk."""
        return 1 << self.level

    @property
    def size(self) -> int:
        """Edge of the chunk in voxels."""
        return CHUNK_CELLS << self.level

    @property
    def origin(self) -> tuple[int, int, int]:
        """Lattice coordinates (in level-0 voxels) of the chunk's minimum corner."""
        s = self.size
        return (self.x * s, self.y * s, self.z * s)

    def origin_array(self) -> np.ndarray:
        return np.array(self.origin, dtype=np.int64)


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
