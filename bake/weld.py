"""Weld chunk meshes exactly: a vertex is identified by the lattice edge it lies on, not by distance.

Every marching-cubes vertex sits on an edge between two samples of its chunk's lattice, and a lattice
edge holds at most one vertex, so (level, global lattice coordinates of the edge's start, axis) is its
key. Two chunks of one level that share a face compute the vertices on it from the same samples with
the same arithmetic (see gpu/shaders/surface_vertex.glsl). A transition cell's coarse vertices lie on
the coarser neighbour's edges and are keyed at its level, so they weld to that neighbour's vertices.
Vertices moved to their secondary positions no longer lie on their edge; the generator reports it
(ChunkMesh.regular_edges).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..gpu.layout import SAMPLES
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


def _positional_keys(mesh: ChunkMesh, positions: np.ndarray, level: int, lattice: int) -> np.ndarray:
    """(V, 5) keys of vertices known to lie on lattice edges of `level`, read off their positions."""
    step_world = np.float32(mesh.voxel_size * mesh.key.step)
    q = positions.astype(np.float64) / (float(step_world) * (1 << (level - mesh.key.level)))
    off = np.abs(q - np.round(q))
    axis = np.argmax(off, axis=1)  # the one coordinate strictly between samples (t >= 1/1024)
    rows = np.arange(len(q))
    if len(q) and ((off >= T_MIN / 4).sum(axis=1) != 1).any():  # float32 rounding stays far below
        raise ValueError("a vertex lies on no lattice edge: not a generator mesh")
    cell = np.round(q).astype(np.int64)
    cell[rows, axis] = np.floor(q[rows, axis]).astype(np.int64)
    origin = np.array(mesh.key[1:], dtype=np.int64) * lattice
    return np.column_stack([np.full(len(q), level), cell + origin, axis])


def _edge_keys(mesh: ChunkMesh) -> np.ndarray:
    """(V, 5) int64: level, edge start on the level's global lattice (x, y, z), axis."""
    if mesh.regular_edges is None:
        return _positional_keys(mesh, mesh.positions, mesh.key.level, 16)
    # Regular vertices may sit at secondary positions: their edges come from the generator. The
    # coarse ones lie on the coarser neighbour's edges, where it has the same vertices.
    ids = mesh.regular_edges.astype(np.int64)
    sample, axis = ids >> 2, ids & 3
    local = np.column_stack([sample % SAMPLES, sample // SAMPLES % SAMPLES, sample // SAMPLES**2])
    origin = np.array(mesh.key[1:], dtype=np.int64) * 16
    regular = np.column_stack([np.full(len(ids), mesh.key.level), local + origin, axis])
    coarse = _positional_keys(mesh, mesh.positions[len(ids):], mesh.key.level + 1, 8)
    return np.concatenate([regular, coarse])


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
