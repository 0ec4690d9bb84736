"""Weld chunk meshes exactly: a vertex is identified by the lattice edge it lies on, not by distance.

Every marching-cubes vertex sits on an edge between two samples of its chunk's lattice. Two chunks of
one level that share a face compute the vertices on it from the same samples with the same arithmetic
(see gpu/shaders/emit_vertices.comp), so the vertex's edge (global lattice coordinates of its start,
and its axis) and its float32 coordinate along that axis are the same in both: that tuple is the key.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..gpu.mesh import ChunkMesh
from ..gpu.reference_mc import T_MIN


@dataclass
class WeldedMesh:
    positions: np.ndarray  # float64 (V, 3), planet space
    normals: np.ndarray  # float32 (V, 3)
    triangles: np.ndarray  # int64 (T, 3)

    @property
    def triangle_count(self) -> int:
        return len(self.triangles)


def _edge_keys(mesh: ChunkMesh) -> np.ndarray:
    """(V, 6) int64: level, edge start on the level's global lattice (x, y, z), axis, float32 bits."""
    step_world = np.float32(mesh.voxel_size * mesh.key.step)
    q = mesh.positions.astype(np.float64) / float(step_world)
    off = np.abs(q - np.round(q))
    axis = np.argmax(off, axis=1)  # the one coordinate strictly between samples (t >= 1/1024)
    if len(q) and (off[np.arange(len(q)), axis] < T_MIN / 4).any():
        raise ValueError("a vertex lies on no lattice edge: not a generator mesh")
    cell = np.round(q).astype(np.int64)
    rows = np.arange(len(q))
    cell[rows, axis] = np.floor(q[rows, axis]).astype(np.int64)
    base = np.array(mesh.key[1:], dtype=np.int64) * 16
    bits = mesh.positions[rows, axis].astype(np.float32).view(np.int32).astype(np.int64)
    level = np.full(len(q), mesh.key.level, dtype=np.int64)
    return np.column_stack([level, cell + base, axis.astype(np.int64), bits])


def weld_chunks(meshes: Sequence[ChunkMesh]) -> WeldedMesh:
    meshes = [m for m in meshes if m.triangle_count]
    if not meshes:
        return WeldedMesh(np.zeros((0, 3)), np.zeros((0, 3), np.float32), np.zeros((0, 3), np.int64))
    keys = np.concatenate([_edge_keys(m) for m in meshes])
    positions = np.concatenate([m.planet_positions() for m in meshes])
    normals = np.concatenate([m.normals for m in meshes])
    offsets = np.cumsum([0] + [m.vertex_count for m in meshes[:-1]])
    triangles = np.concatenate([m.triangles.astype(np.int64) + o for m, o in zip(meshes, offsets)])
    _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    inverse = inverse.ravel()
    return WeldedMesh(positions[first], normals[first], inverse[triangles])
