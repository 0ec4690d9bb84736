"""The generator's output for one chunk: an indexed mesh in the chunk's own frame."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.chunks import ChunkKey, chunk_origin_array


@dataclass(frozen=True, eq=False, slots=True)  # slots: one object per mesh for the cycle collector, not two
class ChunkMesh:
    """Vertices are relative to the chunk origin (float32 stays exact at any planet size).

    positions: float32 (V, 3), Blender units from the chunk's minimum corner.
    normals:   float32 (V, 3), unit, from the density gradient (outward).
    triangles: uint32 (T, 3), indices into positions, counter-clockwise seen from outside.
    transitions: the 6-bit mask of faces built with Transvoxel transition cells (lod/transitions.py).
    coarse_vertices: how many of the last vertices lie on the coarser neighbour's lattice edges (the
        transition cells' half-resolution faces); the rest lie on this chunk's own lattice edges, or
        near them where moved to their secondary positions.
    regular_edges: with transitions, each regular vertex's lattice edge (uint32 sample << 2 | axis, the
        sample (k * 17 + j) * 17 + i), since a vertex moved to its secondary position no longer says
        which edge it came from; None without transitions.
    """

    key: ChunkKey
    voxel_size: float
    positions: np.ndarray
    normals: np.ndarray
    triangles: np.ndarray
    transitions: int = 0
    coarse_vertices: int = 0
    regular_edges: np.ndarray | None = None

    @classmethod
    def empty(cls, key: ChunkKey, voxel_size: float, transitions: int = 0) -> ChunkMesh:
        """A chunk without surface, as both backends return one."""
        none = np.zeros((0, 3), dtype=np.float32)
        return cls(key, voxel_size, none, none.copy(), np.zeros((0, 3), dtype=np.uint32), transitions, 0,
                   np.zeros(0, dtype=np.uint32) if transitions else None)

    @property
    def origin(self) -> np.ndarray:
        """Chunk origin in planet space (float64, Blender units)."""
        return chunk_origin_array(self.key).astype(np.float64) * self.voxel_size

    def planet_positions(self) -> np.ndarray:
        """Vertex positions in planet space, float64."""
        return self.origin + self.positions.astype(np.float64)

    @property
    def vertex_count(self) -> int:
        return len(self.positions)

    @property
    def triangle_count(self) -> int:
        return len(self.triangles)
