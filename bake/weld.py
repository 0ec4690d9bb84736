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

from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from ..core.rows import unique_rows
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


def _positional_keys(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(edge start cell, axis) of vertices known to lie on lattice edges, from their positions q in
    that lattice's cells."""
    off = np.abs(q - np.round(q))
    axis = np.argmax(off, axis=1)  # the one coordinate strictly between samples (t >= 1/1024)
    rows = np.arange(len(q))
    if len(q) and ((off >= T_MIN / 4).sum(axis=1) != 1).any():  # float32 rounding stays far below
        raise ValueError("a vertex lies on no lattice edge: not a generator mesh")
    cell = np.round(q).astype(np.int64)
    cell[rows, axis] = np.floor(q[rows, axis]).astype(np.int64)
    return cell, axis


def edge_keys(meshes: Sequence[ChunkMesh]) -> np.ndarray:
    """(V, 5) int64 for the meshes' vertices in order: level, edge start on the level's global lattice
    (x, y, z), axis. All chunks at once: a bake welds thousands."""
    counts = np.array([m.vertex_count for m in meshes], dtype=np.int64)
    n = int(counts.sum())
    level = np.repeat(np.array([m.key.level for m in meshes], dtype=np.int64), counts)
    step = np.repeat(np.array([float(np.float32(m.voxel_size * m.key.step)) for m in meshes]), counts)
    chunk = np.repeat(np.array([m.key[1:] for m in meshes], dtype=np.int64).reshape(-1, 3), counts, axis=0)
    # Regular vertices may sit at secondary positions: their edges come from the generator. The
    # coarse ones lie on the coarser neighbour's edges, where it has the same vertices.
    reported, coarse = np.zeros(n, dtype=bool), np.zeros(n, dtype=bool)
    ids = np.zeros(n, dtype=np.int64)
    start = 0
    for m in meshes:
        if m.regular_edges is not None:
            regular = len(m.regular_edges)
            reported[start : start + regular] = True
            ids[start : start + regular] = m.regular_edges
            coarse[start + regular : start + m.vertex_count] = True
        start += m.vertex_count
    keys = np.empty((n, 5), dtype=np.int64)
    keys[:, 0] = level + coarse
    sample = ids[reported] >> 2
    keys[reported, 1:4] = np.column_stack([sample % SAMPLES, sample // SAMPLES % SAMPLES, sample // SAMPLES**2])
    keys[reported, 4] = ids[reported] & 3
    read = ~reported
    positions = np.concatenate([m.positions for m in meshes]).astype(np.float64)
    cell, axis = _positional_keys(positions[read] / (step[read] * np.where(coarse[read], 2.0, 1.0))[:, None])
    keys[read, 1:4], keys[read, 4] = cell, axis
    keys[:, 1:4] += chunk * np.where(coarse, 8, 16)[:, None]
    return keys


class ChunkWelder:
    """weld_chunks over meshes that arrive a batch at a time: each batch's edge keys and arrays are
    made as it comes, while the generator makes the next, and the shared vertices are found once at
    the end. The result is the same as weld_chunks of all the meshes in the order they came."""

    def __init__(self) -> None:
        self._keys: list[np.ndarray] = []
        self._positions: list[np.ndarray] = []
        self._normals: list[np.ndarray] = []
        self._triangles: list[np.ndarray] = []
        self._vertices = 0

    def add(self, meshes: Sequence[ChunkMesh]) -> None:
        meshes = [m for m in meshes if m.triangle_count]
        if not meshes:
            return
        self._keys.append(edge_keys(meshes))
        self._positions.append(np.concatenate([m.planet_positions() for m in meshes]))
        self._normals.append(np.concatenate([m.normals for m in meshes]))
        offsets = self._vertices + np.cumsum([0] + [m.vertex_count for m in meshes[:-1]])
        self._triangles.append(np.concatenate([m.triangles.astype(np.int64) + o for m, o in zip(meshes, offsets)]))
        self._vertices += sum(m.vertex_count for m in meshes)

    def finish(self) -> WeldedMesh:
        """The welded mesh; the welder lets go of its batches on the way (a bake's peak memory is
        this step and the mesh write after it), and is empty after."""
        if not self._keys:
            return WeldedMesh(np.zeros((0, 3)), np.zeros((0, 3), np.float32), np.zeros((0, 3), np.int64))
        keys, self._keys = self._keys, []
        first, inverse = unique_rows(np.concatenate(keys))
        del keys
        positions = np.concatenate(self._positions)[first]
        normals = np.concatenate(self._normals)[first]
        triangles = inverse[np.concatenate(self._triangles)]
        self._positions, self._normals, self._triangles, self._vertices = [], [], [], 0
        return WeldedMesh(positions, normals, triangles)


class LevelWelders:
    """A bake's welders: one for the whole bake, or one per LOD level (split_levels)."""

    def __init__(self, split_levels: bool) -> None:
        self._split = split_levels
        self._welders: dict[int | None, ChunkWelder] = {}
        self.chunks = 0

    def add(self, meshes: Sequence[ChunkMesh]) -> None:
        groups: dict[int | None, list[ChunkMesh]] = {}
        for mesh in meshes:
            groups.setdefault(mesh.key.level if self._split else None, []).append(mesh)
        for level, group in groups.items():
            self._welders.setdefault(level, ChunkWelder()).add(group)
        self.chunks += len(meshes)

    @property
    def groups(self) -> int:
        return len(self._welders)

    def finish(self) -> Iterator[tuple[int | None, WeldedMesh]]:
        """(level, or None for the whole bake; its welded mesh), finest level first, each welded when
        it is asked for: one mesh at a time is held, while it is written."""
        for level in sorted(self._welders, key=lambda lv: lv or 0):
            yield level, self._welders.pop(level).finish()


def weld_chunks(meshes: Sequence[ChunkMesh]) -> WeldedMesh:
    welder = ChunkWelder()
    welder.add(meshes)
    return welder.finish()
