"""Group chunks into region meshes, so a scene holds a bounded number of objects however large the plan.

A region is a cube of REGION_SPAN**3 chunks of one level. Its mesh is the concatenation of its chunks'
meshes, in the region's own frame (float32 offsets from the region origin stay exact).
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import NamedTuple

import numpy as np

from .chunks import ChunkKey

REGION_SHIFT = 2
REGION_SPAN = 1 << REGION_SHIFT  # chunks per region edge


class RegionKey(NamedTuple):
    level: int
    x: int
    y: int
    z: int

    def origin(self, voxel_size: float) -> np.ndarray:
        """Planet-space position (float64) of the region's minimum corner."""
        chunk = ChunkKey(self.level, self.x << REGION_SHIFT, self.y << REGION_SHIFT, self.z << REGION_SHIFT)
        return chunk.origin_array().astype(np.float64) * voxel_size

    @property
    def label(self) -> str:
        return f"L{self.level}_{self.x}_{self.y}_{self.z}"


def region_of(key: ChunkKey) -> RegionKey:
    return RegionKey(key.level, key.x >> REGION_SHIFT, key.y >> REGION_SHIFT, key.z >> REGION_SHIFT)


def group_by_region(keys: Iterable[ChunkKey]) -> dict[RegionKey, list[ChunkKey]]:
    groups: dict[RegionKey, list[ChunkKey]] = {}
    for key in sorted(keys):
        groups.setdefault(region_of(key), []).append(key)
    return groups


def merge_meshes(meshes, origin: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(positions relative to origin, normals, triangles) of several ChunkMesh, as one mesh."""
    positions, normals, triangles = [], [], []
    base = 0
    for m in meshes:
        offset = (m.origin - origin).astype(np.float32)
        positions.append(m.positions + offset)
        normals.append(m.normals)
        triangles.append(m.triangles.astype(np.int64) + base)
        base += m.vertex_count
    if not positions:
        return np.zeros((0, 3), np.float32), np.zeros((0, 3), np.float32), np.zeros((0, 3), np.int32)
    return (np.concatenate(positions), np.concatenate(normals),
            np.concatenate(triangles).astype(np.int32))
