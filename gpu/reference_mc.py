"""Marching cubes in numpy, step for step what classify.comp and emit.comp do on the GPU.

Vertices are numbered by sample, then edge axis, and triangles by cell, exactly like the GPU's prefix sums,
so the two backends' arrays can be compared element by element.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from . import mc_tables as mc
from .edge_clamp import edge_clamp
from .layout import CELLS, GRID, SAMPLES
from .reference_transvoxel import secondary_positions, transition_mesh


def cube_configs(inside: np.ndarray) -> np.ndarray:
    """The marching-cubes configuration of every cell from inside[..., k, j, i] over SAMPLES**3 samples
    (any leading axes: one chunk or a group), int32 [..., CELLS, CELLS, CELLS]."""
    cube = np.zeros(inside.shape[:-3] + (CELLS, CELLS, CELLS), dtype=np.int32)
    for c, (cx, cy, cz) in enumerate(mc.CORNERS):
        cube |= inside[..., cz : cz + CELLS, cy : cy + CELLS, cx : cx + CELLS].astype(np.int32) << c
    return cube


def cell_edge_ids(cells: np.ndarray, configs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(edge ids (sample * 3 + axis) of each cell's triangle corners, -1 padding marked False in the
    second array) for flat cell indices and their configurations: (M, 16) each."""
    edges = mc.TRI_TABLE[configs]  # (M, 16) cell edges, -1 padded
    valid = edges >= 0
    ck, cj, ci = np.unravel_index(cells, (CELLS, CELLS, CELLS))
    e = np.where(valid, edges, 0)
    sx = ci[:, None] + mc.EDGE_START[e, 0]
    sy = cj[:, None] + mc.EDGE_START[e, 1]
    sz = ck[:, None] + mc.EDGE_START[e, 2]
    return ((sz * SAMPLES + sy) * SAMPLES + sx) * 3 + mc.EDGE_AXIS[e], valid


class _SurfaceVertices(NamedTuple):
    d: np.ndarray  # (n, SAMPLES, SAMPLES, SAMPLES): the samples that carry the surface
    inside: np.ndarray  # d < 0
    grad: np.ndarray  # (n, SAMPLES, SAMPLES, SAMPLES, 3) central differences through the apron
    vertex_of_edge: np.ndarray  # (n, SAMPLES**3 * 3): each lattice edge's vertex index in its chunk
    where: tuple  # (chunk, k, j, i, axis) of each vertex, in order
    base: np.ndarray  # (V, 3) float32 positions in cells
    normals: np.ndarray  # (V, 3)


def _surface_vertices(grids: np.ndarray, well_shaped: bool) -> _SurfaceVertices:
    """One vertex per crossed lattice edge of each grid (n, GRID, GRID, GRID), numbered per chunk by
    sample (k, j, i), then by the axis of the sample's forward edge; normals from the gradient."""
    n = len(grids)
    d = grids[:, 1:-1, 1:-1, 1:-1]
    inside = d < 0
    grad = np.stack(
        [
            grids[:, 1:-1, 1:-1, 2:] - grids[:, 1:-1, 1:-1, :-2],
            grids[:, 1:-1, 2:, 1:-1] - grids[:, 1:-1, :-2, 1:-1],
            grids[:, 2:, 1:-1, 1:-1] - grids[:, :-2, 1:-1, 1:-1],
        ],
        axis=-1,
    )
    crossed = np.zeros((n, SAMPLES, SAMPLES, SAMPLES, 3), dtype=bool)  # [chunk, k, j, i, axis]
    crossed[:, :, :, :-1, 0] = inside[:, :, :, :-1] != inside[:, :, :, 1:]
    crossed[:, :, :-1, :, 1] = inside[:, :, :-1, :] != inside[:, :, 1:, :]
    crossed[:, :-1, :, :, 2] = inside[:, :-1, :, :] != inside[:, 1:, :, :]
    vertex_of_edge = np.cumsum(crossed.reshape(n, -1), axis=1, dtype=np.int64) - 1

    c, k, j, i, axis = np.nonzero(crossed)
    di, dj, dk = (axis == 0).astype(int), (axis == 1).astype(int), (axis == 2).astype(int)
    d0 = d[c, k, j, i]
    d1 = d[c, k + dk, j + dj, i + di]
    t_min, t_max = edge_clamp(well_shaped)
    t = np.clip(d0 / (d0 - d1), t_min, t_max)
    base = np.stack([i, j, k], axis=-1).astype(np.float32)
    along = base[np.arange(len(axis)), axis] + t
    base[np.arange(len(axis)), axis] = along
    g0 = grad[c, k, j, i]
    g1 = grad[c, k + dk, j + dj, i + di]
    g = g0 + t[:, None] * (g1 - g0)
    normals = g / np.sqrt(np.sum(g * g, axis=-1, keepdims=True))
    return _SurfaceVertices(d, inside, grad, vertex_of_edge, (c, k, j, i, axis), base, normals)


def mesh_from_grid(grid: np.ndarray, step_world: float,
                   well_shaped: bool = True) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(positions, normals, triangles) for one chunk's density grid[z, y, x] of GRID**3 float32."""
    return chunk_mesh_arrays(grid, step_world, well_shaped=well_shaped)[:3]


def chunk_mesh_arrays(grid: np.ndarray, step_world: float, transitions: int = 0, siblings: int = 0,
                      well_shaped: bool = True):
    """(positions, normals, triangles, coarse vertices, regular edges) for one chunk's grid[z, y, x].

    transitions: the chunk's transition mask (lod/transitions.py): the faces that meet a coarser chunk
    get Transvoxel transition cells, appended after the regular vertices and triangles, and the last
    `coarse vertices` vertices are theirs. siblings: the faces towards chunks of the same parent
    (reference_transvoxel.sibling_faces). well_shaped: the sliver-free mesher (edge_clamp, and the
    plan's agreement bits for the secondary positions). regular edges: each regular vertex's lattice edge, sample << 2
    | axis, as the GPU's vertex_items hold them.
    """
    assert grid.shape == (GRID, GRID, GRID)
    surface = _surface_vertices(grid[None], well_shaped)
    d, inside, grad, vertex_of_edge = surface.d[0], surface.inside[0], surface.grad[0], surface.vertex_of_edge[0]
    _, k, j, i, axis = surface.where
    base, normals = surface.base, surface.normals
    step = np.float32(step_world)
    if transitions:
        base = secondary_positions(base, normals, transitions, siblings, well_shaped)
    positions = base * step

    flat = cube_configs(inside).ravel()
    cells = np.nonzero(mc.TRI_COUNT[flat])[0]
    edge_id, valid = cell_edge_ids(cells, flat[cells])
    triangles = vertex_of_edge[edge_id[valid]].astype(np.uint32).reshape(-1, 3)
    coarse = 0
    if transitions:
        extra_pos, extra_nrm, extra_tri = transition_mesh(d, grad, vertex_of_edge, len(positions), transitions,
                                                           well_shaped)
        positions = np.concatenate([positions, extra_pos * step])
        normals = np.concatenate([normals, extra_nrm])
        triangles = np.concatenate([triangles, extra_tri])
        coarse = len(extra_pos)
    regular_edges = ((((k * SAMPLES + j) * SAMPLES + i) << 2) | axis).astype(np.uint32)
    return positions.astype(np.float32), normals.astype(np.float32), triangles, coarse, regular_edges


def group_mesh_arrays(grids: np.ndarray, step_worlds, well_shaped: bool = True) -> list:
    """chunk_mesh_arrays(grid, step)[:3] for chunks without transition cells, all at once: the same
    operations with a leading chunk axis, so each numpy call is long enough for threads to overlap.
    Byte for byte what chunk_mesh_arrays gives each chunk."""
    n = len(grids)
    assert grids.shape == (n, GRID, GRID, GRID)
    surface = _surface_vertices(grids, well_shaped)
    inside, vertex_of_edge, normals = surface.inside, surface.vertex_of_edge, surface.normals
    c = surface.where[0]
    steps = np.asarray(step_worlds, dtype=np.float32)
    positions = surface.base * steps[c][:, None]

    flat = cube_configs(inside).reshape(n, -1)
    cc, cells = np.nonzero(mc.TRI_COUNT[flat])
    configs = flat[cc, cells]
    edge_id, valid = cell_edge_ids(cells, configs)
    owner = np.broadcast_to(cc[:, None], edge_id.shape)
    triangles = vertex_of_edge[owner[valid], edge_id[valid]].astype(np.uint32).reshape(-1, 3)
    vertex_split = np.cumsum(np.bincount(c, minlength=n))[:-1]
    triangle_split = np.cumsum(np.bincount(cc, weights=mc.TRI_COUNT[configs], minlength=n).astype(np.int64))[:-1]
    positions, normals = positions.astype(np.float32), normals.astype(np.float32)
    return list(zip(np.split(positions, vertex_split), np.split(normals, vertex_split),
                    np.split(triangles, triangle_split)))
