"""Group chunks into region meshes, so a scene holds a bounded number of objects however large the plan.

A region is a cube of REGION_SPAN**3 chunks of one level. Its mesh is the concatenation of its chunks'
meshes, in the region's own frame (float32 offsets from the region origin stay exact).
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import NamedTuple

import numpy as np

from .attributes import surface_height_slope
from .chunks import CHUNK_CELLS, ChunkKey, chunk_origin_array, key_array
from .mesh_edges import triangle_edges
from .settings import PlanetSettings

REGION_SHIFT = 2
REGION_SPAN = 1 << REGION_SHIFT  # chunks per region edge


# A region key: (level, x, y, z) of the region's cube of REGION_SPAN**3 chunks, a plain tuple of ints
# for the cycle collector's sake, as a ChunkKey is.
RegionKey = tuple[int, int, int, int]


def region_origin(region: RegionKey, voxel_size: float) -> np.ndarray:
    """Planet-space position (float64) of the region's minimum corner."""
    level, x, y, z = region
    chunk = (level, x << REGION_SHIFT, y << REGION_SHIFT, z << REGION_SHIFT)
    return chunk_origin_array(chunk).astype(np.float64) * voxel_size


def region_label(region: RegionKey) -> str:
    """The region's name in object and mesh names, "L<level>_<x>_<y>_<z>"."""
    return "L{}_{}_{}_{}".format(*region)


def region_of(key: ChunkKey) -> RegionKey:
    level, x, y, z = key
    return (level, x >> REGION_SHIFT, y >> REGION_SHIFT, z >> REGION_SHIFT)


def group_by_region(keys: Iterable[ChunkKey]) -> dict[RegionKey, list[ChunkKey]]:
    """Keys by region, each region's in key order, the regions in the order of their first keys (as
    grouping the sorted keys gives them). Grouped first and each group sorted on its own: a live tick
    does this for a whole forecast plan, and sorting the whole plan took twice as long."""
    groups: dict[RegionKey, list[ChunkKey]] = {}
    for key in keys:
        level, x, y, z = key
        region = (level, x >> REGION_SHIFT, y >> REGION_SHIFT, z >> REGION_SHIFT)
        group = groups.get(region)
        if group is None:
            groups[region] = [key]
        else:
            group.append(key)
    for group in groups.values():
        group.sort()
    return dict(sorted(groups.items(), key=lambda item: item[1][0]))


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


class RegionPiece(NamedTuple):
    """One chunk's share of its region mesh, ready to concatenate: positions in the region's frame and
    the material's attributes. Made once per chunk mesh, so rewriting a region whose other chunks
    changed costs a concatenation, not a re-derivation (a cube move rewrites each region several times).
    A named tuple, unlike the keys: it holds its ChunkMesh, so the cycle collector tracks it anyway."""

    source: object  # the ChunkMesh it was made from (identity tells whether it is stale)
    positions: np.ndarray  # float32 (V, 3), relative to the region origin
    normals: np.ndarray  # float32 (V, 3)
    height: np.ndarray  # float32 (V,)
    slope: np.ndarray  # float32 (V,)
    triangles: np.ndarray  # int32 (T, 3), indices into this piece
    # Blender's .edge_verts, int32 (E, 2) into this piece, and .corner_edge, int32 (3T,) into them; None
    # unless made for live mode (pieces_with_edges): a write without them lets Blender derive them.
    edges: np.ndarray | None
    corner_edges: np.ndarray | None


class RegionMesh(NamedTuple):
    """One region's arrays, as mesh_writer.fill_mesh takes them."""

    positions: np.ndarray
    normals: np.ndarray
    triangles: np.ndarray
    floats: dict[str, np.ndarray]  # float point attributes: "height", "slope"
    edges: np.ndarray | None  # None unless every piece had its edges
    corner_edges: np.ndarray | None


def region_pieces(meshes, planet: PlanetSettings, with_edges: bool = False) -> list[RegionPiece]:
    """The pieces of several ChunkMesh in their regions' frames (see RegionPiece), in one vectorised
    pass: per chunk, numpy's call overhead would cost more than the arithmetic. with_edges: with their
    edges too, for a thread beside Blender's (numpy's edges cost about what Blender's own pass does,
    but once per chunk mesh instead of once per write, and off the main thread)."""
    if not meshes:
        return []
    counts = np.array([m.vertex_count for m in meshes])
    keys = key_array([m.key for m in meshes])  # (level, x, y, z), exact in the planet's range
    size = (np.int64(CHUNK_CELLS) << keys[:, :1])  # voxels per chunk edge
    # A chunk's offset in its region is small and exact; the region origin (as region_origin) carries
    # the magnitude. Region objects sit at the origin for the planet's voxel size; a chunk still shown
    # from other settings (another voxel size, until its replacement arrives) was built at its own
    # size, so its offset adds the difference between the two origins (exactly 0 for the usual chunk).
    voxels = np.array([m.voxel_size for m in meshes], np.float64)[:, None]
    lattice = (((keys[:, 1:] >> REGION_SHIFT) << REGION_SHIFT) * size).astype(np.float64)
    shifts = ((keys[:, 1:] & (REGION_SPAN - 1)) * size).astype(np.float64) * voxels
    shifts += lattice * (voxels - planet.voxel_size)
    origins = lattice * planet.voxel_size
    positions = np.concatenate([m.positions for m in meshes]) + np.repeat(shifts.astype(np.float32), counts, axis=0)
    normals = np.concatenate([m.normals for m in meshes]).astype(np.float32, copy=False)
    planet_positions = positions + np.repeat(origins, counts, axis=0)  # float64
    cells = np.repeat(planet.voxel_size * (2.0 ** keys[:, 0]), counts)
    height, slope = surface_height_slope(planet_positions, normals, planet, cells)
    triangles = [_as_int32(m.triangles) for m in meshes]
    ends = np.cumsum(counts).tolist()
    starts = [0] + ends[:-1]
    edges = _piece_edges(triangles, counts) if with_edges else [(None, None)] * len(meshes)
    return [RegionPiece(m, positions[a:b], normals[a:b], height[a:b], slope[a:b], t, *e)
            for m, t, a, b, e in zip(meshes, triangles, starts, ends, edges)]


EDGE_RUN_TRIANGLES = 1 << 15  # triangles per sort: longer runs page-fault their temporaries afresh


def _piece_edges(triangles: list[np.ndarray], counts: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    """(edges, corner_edges) of each piece, local to it, from one sort per run of pieces (per piece,
    numpy's call overhead would cost more than the sort)."""
    out = []
    run, run_triangles = [], 0
    for n, t in enumerate(triangles):
        run.append(n)
        run_triangles += len(t)
        if run_triangles >= EDGE_RUN_TRIANGLES or n == len(triangles) - 1:
            out += _run_edges([triangles[i] for i in run], counts[run[0] : run[-1] + 1])
            run, run_triangles = [], 0
    return out


def _run_edges(triangles: list[np.ndarray], counts: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    vertex_starts = np.concatenate(([0], np.cumsum(counts)[:-1])).astype(np.int32)  # a run: far below 2**31
    triangle_counts = [len(t) for t in triangles]
    joined = np.concatenate(triangles)
    joined += np.repeat(vertex_starts, triangle_counts)[:, None]
    edges, corner_edges = triangle_edges(joined, int(counts.sum()))
    # Edges come in vertex order, and a piece's vertices follow the piece before's: each piece's edges
    # lie together, in piece order.
    edge_starts = np.searchsorted(edges[:, 0], vertex_starts).tolist()
    edge_ends = edge_starts[1:] + [len(edges)]
    corner_ends = np.cumsum(triangle_counts).tolist()
    corner_starts = [0] + corner_ends[:-1]
    return [(edges[ea:eb] - v, corner_edges[3 * ca : 3 * cb] - ea)
            for v, ea, eb, ca, cb in zip(vertex_starts.tolist(), edge_starts, edge_ends, corner_starts, corner_ends)]


def pieces_with_triangles(meshes, planet: PlanetSettings) -> list[RegionPiece]:
    """The region pieces of the meshes with triangles: a job's `prepare` function, so the generator
    thread makes them while Blender's main thread works (the stream takes them as the meshes arrive)."""
    return region_pieces([m for m in meshes if m.triangle_count], planet)


def pieces_with_edges(meshes, planet: PlanetSettings) -> list[RegionPiece]:
    """pieces_with_triangles with their edges: live mode's `prepare`, where the main thread's time per
    tick is what counts. A frame loop waits for the generator as well as for its writes, and on a CPU
    driver the edges would lengthen the generator's turn about as much as they shorten the writes."""
    return region_pieces([m for m in meshes if m.triangle_count], planet, with_edges=True)


def _as_int32(triangles: np.ndarray) -> np.ndarray:
    """Triangle indices as int32 without a copy where they are uint32 already (indices < 2**31)."""
    t = np.ascontiguousarray(triangles)
    return t.view(np.int32) if t.dtype == np.uint32 else t.astype(np.int32)


def merge_pieces(pieces) -> RegionMesh:
    """One region's mesh from its chunks' pieces (see RegionMesh)."""
    pieces = [p for p in pieces if len(p.triangles)]
    if not pieces:
        empty = np.zeros((0, 3), np.float32)
        return RegionMesh(empty, empty, np.zeros((0, 3), np.int32),
                          {"height": np.zeros(0, np.float32), "slope": np.zeros(0, np.float32)},
                          None, None)
    # Offsets added piece by piece, then one concatenation: no (T,)-long offset arrays to build (about
    # a fifth faster for a region of 30 pieces).
    bases = np.cumsum([0] + [len(p.positions) for p in pieces[:-1]]).tolist()
    edges = corner_edges = None
    if all(p.edges is not None for p in pieces):
        edge_bases = np.cumsum([0] + [len(p.edges) for p in pieces[:-1]]).tolist()
        edges = np.concatenate([p.edges + b for p, b in zip(pieces, bases)])
        corner_edges = np.concatenate([p.corner_edges + b for p, b in zip(pieces, edge_bases)])
    return RegionMesh(np.concatenate([p.positions for p in pieces]), np.concatenate([p.normals for p in pieces]),
                      np.concatenate([p.triangles + b for p, b in zip(pieces, bases)]),
                      {"height": np.concatenate([p.height for p in pieces]),
                       "slope": np.concatenate([p.slope for p in pieces])},
                      edges, corner_edges)
