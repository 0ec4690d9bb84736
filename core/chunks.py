"""Chunk addressing: integer keys on a grid per level, exact at any planet size."""

from __future__ import annotations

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
