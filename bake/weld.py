"""Weld chunk meshes exactly: a vertex is identified by the lattice edge it lies on, not by distance.

Every marching-cubes vertex sits on an edge between two samples of its chunk's lattice, and a lattice
edge holds at most one vertex, so (level, global lattice coordinates of the edge's start, axis) is its
key. Two chunks of one level that share a face compute the vertices on it from the same samples with
the same arithmetic (see gpu/shaders/surface_vertex.glsl). A transition cell's coarse vertices lie on
the coarser neighbour's edges and are keyed at its level, so they weld to that neighbour's vertices.
Vertices moved to their secondary positions belong to one chunk only and keep a key of their own.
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


def _edge_keys(mesh: ChunkMesh, ordinal: int) -> np.ndarray:
    """(V, 5) int64: level, edge start on the level's global lattice (x, y, z), axis."""
    step_world = np.float32(mesh.voxel_size * mesh.key.step)
    regular = mesh.vertex_count - mesh.coarse_vertices
    scale = np.where(np.arange(mesh.vertex_count) < regular, 1.0, 2.0)[:, None]
    q = mesh.positions.astype(np.float64) / (float(step_world) * scale)
    off = np.abs(q - np.round(q))
    axis = np.argmax(off, axis=1)  # the one coordinate strictly between samples (t >= 1/1024)
    rows = np.arange(len(q))
    off_axes = np.sum(off >= T_MIN / 4, axis=1)  # float32 rounding stays far below T_MIN / 4
    if (off_axes == 0).any():
        raise ValueError("a vertex lies on no lattice edge: not a generator mesh")
    on_edge = off_axes == 1
    if not mesh.transitions and not on_edge.all():
        raise ValueError("a vertex lies off its lattice edge: not a generator mesh")
    cell = np.round(q).astype(np.int64)
    cell[rows, axis] = np.floor(q[rows, axis]).astype(np.int64)
    base = np.array(mesh.key[1:], dtype=np.int64) * 16
    level = np.full(len(q), mesh.key.level, dtype=np.int64)
    coarse = rows >= regular
    cell[coarse] += base // 2
    cell[~coarse] += base
    level[coarse] += 1
    keys = np.column_stack([level, cell, axis.astype(np.int64)])
    private = ~on_edge  # moved to a secondary position: no other chunk has it
    keys[private] = np.column_stack([np.full(private.sum(), -1), np.full(private.sum(), ordinal),
                                     rows[private], np.zeros((private.sum(), 2), dtype=np.int64)])
    return keys


def weld_chunks(meshes: Sequence[ChunkMesh]) -> WeldedMesh:
    meshes = [m for m in meshes if m.triangle_count]
    if not meshes:
        return WeldedMesh(np.zeros((0, 3)), np.zeros((0, 3), np.float32), np.zeros((0, 3), np.int64))
    keys = np.concatenate([_edge_keys(m, i) for i, m in enumerate(meshes)])
    positions = np.concatenate([m.planet_positions() for m in meshes])
    normals = np.concatenate([m.normals for m in meshes])
    offsets = np.cumsum([0] + [m.vertex_count for m in meshes[:-1]])
    triangles = np.concatenate([m.triangles.astype(np.int64) + o for m, o in zip(meshes, offsets)])
    _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    inverse = inverse.ravel()
    return WeldedMesh(positions[first], normals[first], inverse[triangles])
