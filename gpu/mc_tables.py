"""Marching-cubes tables, derived here from first principles instead of pasted from a listing.

For each of the 256 corner sign patterns, the surface crosses the cube's boundary along segments, one
or two per face. We orient every segment so the inside corners lie on its left seen from outside the
cube, chain the segments into closed loops and triangulate each loop without chords of a face
(loop_triangulation.py). On a face with four crossed
edges (the ambiguous case) the two inside corners are always kept apart. That decision depends only on
the face's own four corners, so two cells sharing a face always agree on it and the surface is closed,
unlike the classic Lorensen table whose complementary cases disagree and leave holes. Where no face is
ambiguous the loops, and so the triangle counts, equal the classic table's (Lorensen & Cline 1987;
Bourke, "Polygonising a scalar field", 1994).

Corner c sits at CORNERS[c]; cell edge e joins corners EDGES[e], ordered from the lower to the higher
coordinate so an edge shared by several cells is always interpolated in the same direction.
"""

from __future__ import annotations

from functools import cache

import numpy as np

from .loop_triangulation import closed_loops, triangulate_loop

CORNERS = np.array(
    [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)],
    dtype=np.int32,
)
EDGES = np.array(
    [(0, 1), (3, 2), (4, 5), (7, 6), (0, 3), (1, 2), (4, 7), (5, 6), (0, 4), (1, 5), (3, 7), (2, 6)],
    dtype=np.int32,
)
EDGE_AXIS = np.array([int(np.argmax(CORNERS[b] - CORNERS[a])) for a, b in EDGES], dtype=np.int32)
EDGE_START = CORNERS[EDGES[:, 0]].copy()  # cell-relative lattice point where each edge starts

# Faces as (axis, side, corners in cyclic order); the outward face normal is +/- that axis.
_FACES = []
for _axis in range(3):
    for _side in (0, 1):
        ring = [c for c in range(8) if CORNERS[c][_axis] == _side]
        centre = CORNERS[ring].mean(axis=0)
        u, v = [a for a in range(3) if a != _axis]
        ring.sort(key=lambda c: np.arctan2(CORNERS[c][v] - centre[v], CORNERS[c][u] - centre[u]))
        _FACES.append((_axis, _side, ring))


def _edge_between(a: int, b: int) -> int:
    for e, (p, q) in enumerate(EDGES):
        if {int(p), int(q)} == {a, b}:
            return e
    raise KeyError((a, b))


def _face_segments(config: int, axis: int, side: int, ring: list[int]) -> list[tuple[int, int]]:
    """Directed segments (edge -> edge) on one face, inside corners on the left seen from outside."""
    inside = [(config >> c) & 1 == 1 for c in ring]
    normal = np.zeros(3)
    normal[axis] = 1.0 if side else -1.0
    cut = [i for i in range(4) if inside[i] != inside[(i + 1) % 4]]
    if not cut:
        return []
    mid = {i: (CORNERS[ring[i]] + CORNERS[ring[(i + 1) % 4]]) / 2.0 for i in cut}
    if len(cut) == 2:
        pairs = [(cut[0], cut[1])]
        pivots = [next(i for i in range(4) if inside[i])]
    else:  # ambiguous: cut each inside corner off on its own
        pairs, pivots = [], []
        for i in range(4):
            if inside[i]:
                pairs.append(((i - 1) % 4, i))  # the two ring edges touching corner i
                pivots.append(i)
    segments = []
    for (i, j), pivot in zip(pairs, pivots):
        pa, pb, pin = mid[i], mid[j], CORNERS[ring[pivot]].astype(float)
        if np.dot(np.cross(pb - pa, pin - pa), normal) < 0:
            i, j = j, i
        edge_i = _edge_between(ring[i], ring[(i + 1) % 4])
        edge_j = _edge_between(ring[j], ring[(j + 1) % 4])
        segments.append((edge_i, edge_j))
    return segments


def _edge_midpoint(e: int) -> np.ndarray:
    return (CORNERS[EDGES[e][0]] + CORNERS[EDGES[e][1]]) / 2.0


def _edges_share_face(a: int, b: int) -> bool:
    ends = CORNERS[[*EDGES[a], *EDGES[b]]]
    return bool(np.any(np.all(ends == ends[0], axis=0)))


@cache  # many configurations share a loop
def _triangulate_loop(loop: tuple[int, ...]) -> list[tuple[int, int, int]]:
    return triangulate_loop(loop, _edge_midpoint, _edges_share_face)


def _triangulate(config: int) -> list[tuple[int, int, int]]:
    segments = [seg for axis, side, ring in _FACES for seg in _face_segments(config, axis, side, ring)]
    # Counter-clockwise triangles seen from the outside region, i.e. normals along +density.
    return [tri for loop in closed_loops(segments) for tri in _triangulate_loop(loop)]


def derive() -> tuple[np.ndarray, np.ndarray]:
    """The (table, counts) pair from first principles: about half a second, so the extension ships its
    result (gpu/derived_tables.py, written by tools/derive_tables.py) and a test re-derives it."""
    table = np.full((256, 16), -1, dtype=np.int32)
    counts = np.zeros(256, dtype=np.int32)
    for config in range(256):
        tris = _triangulate(config)
        assert len(tris) <= 5, (config, len(tris))
        counts[config] = len(tris)
        flat = [e for tri in tris for e in tri]
        table[config, : len(flat)] = flat
    return table, counts


@cache
def _build() -> tuple[np.ndarray, np.ndarray]:
    from .derived_tables import MC_COUNTS, MC_TABLE
    from .packed_tables import decode

    return decode(MC_TABLE, (256, 16)), decode(MC_COUNTS, (256,))


def __getattr__(name: str):
    """TRI_TABLE and TRI_COUNT, decoded on first use: registering the add-on imports this module, and
    Blender's start-up should not pay for it."""
    if name in ("TRI_TABLE", "TRI_COUNT"):
        return _build()[name == "TRI_COUNT"]
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
