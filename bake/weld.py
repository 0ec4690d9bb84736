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

from ..core.chunks import chunk_step
from ..core.rows import unique_rows
from ..gpu.edge_clamp import T_MIN
from ..gpu.layout import CELLS, SAMPLES
from ..gpu.mesh import ChunkMesh


@dataclass
class WeldedMesh:
    positions: np.ndarray  # float64 (V, 3), planet space
    normals: np.ndarray  # float32 (V, 3)
    triangles: np.ndarray  # int32 (T, 3), as Blender stores corners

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
    return _edge_keys(meshes)[0]


def _edge_keys(meshes: Sequence[ChunkMesh]) -> tuple[np.ndarray, np.ndarray]:
    """(edge_keys, whether each vertex is inside its chunk): on a regular edge whose line lies off the
    chunk's faces, so no other chunk has a vertex with its key (a chunk has one vertex an edge)."""
    counts = np.array([m.vertex_count for m in meshes], dtype=np.int64)
    n = int(counts.sum())
    level = np.repeat(np.array([m.key[0] for m in meshes], dtype=np.int64), counts)
    step = np.repeat(np.array([float(np.float32(m.voxel_size * chunk_step(m.key))) for m in meshes]), counts)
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
    # Inside: off the faces on both axes across the edge (a coarse vertex lies on the neighbour's edge).
    local = keys[:, 1:4]
    across = np.arange(3) != keys[:, 4:5]
    inside = ~coarse & (((local > 0) & (local < CELLS)) | ~across).all(axis=1)
    keys[:, 1:4] += chunk * np.where(coarse, 8, 16)[:, None]
    return keys, inside


class ChunkWelder:
    """weld_chunks over meshes that arrive a batch at a time, while the generator makes the next.

    A vertex inside its chunk (see _edge_keys) is the only one with its key, so it gets its place in
    the welded mesh as its batch comes; only the vertices on chunk faces, about a fifth, wait for the
    end, where one sort of their keys finds the shared ones. The result is the same as weld_chunks of
    all the meshes in the order they came."""

    def __init__(self) -> None:
        self._inside_positions: list[np.ndarray] = []
        self._inside_normals: list[np.ndarray] = []
        self._face_keys: list[np.ndarray] = []
        self._face_positions: list[np.ndarray] = []
        self._face_normals: list[np.ndarray] = []
        self._triangles: list[np.ndarray] = []  # welded index if >= 0, else -1 - index among face vertices
        self._inside = 0
        self._faces = 0

    def add(self, meshes: Sequence[ChunkMesh]) -> None:
        meshes = [m for m in meshes if m.triangle_count]
        if not meshes:
            return
        keys, inside = _edge_keys(meshes)
        positions = np.concatenate([m.planet_positions() for m in meshes])
        normals = np.concatenate([m.normals for m in meshes])
        place = np.empty(len(keys), dtype=np.int32)
        inside_count = int(inside.sum())
        place[inside] = np.arange(self._inside, self._inside + inside_count)
        place[~inside] = -1 - np.arange(self._faces, self._faces + len(keys) - inside_count)
        self._inside += inside_count
        self._faces += len(keys) - inside_count
        self._inside_positions.append(positions[inside])
        self._inside_normals.append(normals[inside])
        self._face_keys.append(keys[~inside])
        self._face_positions.append(positions[~inside])
        self._face_normals.append(normals[~inside])
        offsets = np.cumsum([0] + [m.vertex_count for m in meshes[:-1]])
        corners = np.concatenate([m.triangles.astype(np.int64) + o for m, o in zip(meshes, offsets)])
        self._triangles.append(place[corners])

    def finish(self) -> WeldedMesh:
        """The welded mesh: the inside vertices in the order they came, then the distinct face
        vertices in key order (each the first copy that came). The welder lets go of its batches as
        it copies them into the result (a bake's peak memory is this step and the mesh write after
        it), and is empty after."""
        if not self._triangles:
            return WeldedMesh(np.zeros((0, 3)), np.zeros((0, 3), np.float32), np.zeros((0, 3), np.int32))
        face_keys = np.concatenate(_drain(self._face_keys))
        first, inverse = unique_rows(face_keys) if len(face_keys) else (np.zeros(0, np.int64),) * 2
        del face_keys
        inside = self._inside
        positions = _joined(self._inside_positions, inside + len(first), np.float64)
        positions[inside:] = np.concatenate(_drain(self._face_positions))[first]
        normals = _joined(self._inside_normals, inside + len(first), np.float32)
        normals[inside:] = np.concatenate(_drain(self._face_normals))[first]
        for part in self._triangles:  # face vertices: their place among the distinct ones, after the inside
            on_faces = part < 0
            part[on_faces] = inside + inverse[-1 - part[on_faces]]
        triangles = _joined(self._triangles, sum(len(t) for t in self._triangles), np.int32)
        self.__init__()
        return WeldedMesh(positions, normals, triangles)


def _drain(parts: list) -> list:
    """The list's items, the list emptied (so the caller's copy is the last reference)."""
    items = parts[:]
    parts.clear()
    return items


def _joined(parts: list[np.ndarray], rows: int, dtype) -> np.ndarray:
    """The parts one after another at the top of a (rows, 3) array, each let go once copied."""
    out = np.empty((rows, 3), dtype=dtype)
    at = 0
    while parts:
        part = parts.pop(0)
        out[at:at + len(part)] = part
        at += len(part)
    return out


class LevelWelders:
    """A bake's welders: one for the whole bake, or one per LOD level (split_levels)."""

    def __init__(self, split_levels: bool) -> None:
        self._split = split_levels
        self._welders: dict[int | None, ChunkWelder] = {}
        self.chunks = 0

    def add(self, meshes: Sequence[ChunkMesh]) -> None:
        groups: dict[int | None, list[ChunkMesh]] = {}
        for mesh in meshes:
            groups.setdefault(mesh.key[0] if self._split else None, []).append(mesh)  # key[0]: its level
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
