"""Transvoxel transition-cell tables, derived here the same way gpu/mc_tables.py derives its own.

Source: Eric Lengyel, "Voxel-Based Terrain for Real-Time Virtual Simulations", PhD thesis, UC Davis
2010, chapter 4 (the transition cell and its 512 cases, the transition width and the secondary vertex
positions); the tables at transvoxel.org list the same cell. We rebuild the cell's triangles from its
faces instead of pasting Lengyel's listing, so every face decision is provably the one the regular
cells and the coarse neighbour make (the closure argument is the same as in mc_tables.py).

A transition cell sits on a chunk face that meets a neighbour one level coarser and spans one coarse
face square, i.e. 2x2 fine squares. In its own frame (u, v across the face in fine cells, w pointing
into the chunk) it is a slab: the half-resolution face at w = 0 (the coarse square, shared with the
coarse neighbour), the full-resolution face at w = 1 (four fine squares, shared with the chunk's
regular cells) and four pentagons at its sides (three fine samples above two coarse ones, shared with
the next transition cell). The coarse corners carry the same densities as the fine corners below them,
so only the 9 fine samples choose the case: bit i + 3 * j is fine sample (i, j) inside (density < 0).

Every face is cut with the marching-cubes rule of mc_tables.py (a segment from each inside run's exit
crossing to its entry crossing, walking the face counter-clockwise seen from outside, so inside corners
of an ambiguous square are kept apart). Each crossing lies on exactly two faces, so the segments chain
into closed loops, triangulated as in loop_triangulation.py (never with a chord of a face).

Crossings ("transition edges") are numbered: 0-5 fine edges along u, 6-11 fine edges along v, 12-15
coarse edges (on the half-resolution face). TEDGE_START/TEDGE_AXIS/TEDGE_LENGTH give each one's start
sample (i, j), its axis (0 = u, 1 = v) and its length in fine cells (1 fine, 2 coarse).
"""

from __future__ import annotations

from functools import cache

import numpy as np

from .loop_triangulation import closed_loops, triangulate_loop

FINE = [(i, j) for j in range(3) for i in range(3)]  # sample (i, j) has case bit i + 3 * j
_edges: list[tuple[int, int, int, int]] = []  # (i, j, axis, length)
_edges += [(i, j, 0, 1) for j in range(3) for i in range(2)]
_edges += [(i, j, 1, 1) for i in range(3) for j in range(2)]
_edges += [(0, 0, 0, 2), (0, 2, 0, 2), (0, 0, 1, 2), (2, 0, 1, 2)]
TEDGE_START = np.array([(i, j) for i, j, _, _ in _edges], dtype=np.int32)
TEDGE_AXIS = np.array([a for _, _, a, _ in _edges], dtype=np.int32)
TEDGE_LENGTH = np.array([n for _, _, _, n in _edges], dtype=np.int32)
COARSE_EDGES = tuple(range(12, 16))
MAX_TRIANGLES = 12  # Lengyel's bound for the transition cell; asserted by derive


def _edge_id(p: tuple[int, int], q: tuple[int, int], length: int) -> int:
    (i, j), (k, m) = sorted([p, q])
    axis = 0 if m == j else 1
    return _edges.index((i, j, axis, length))


# Polyhedron vertices: ("f", i, j) fine at w = 1, ("c", i, j) coarse at w = 0 (i, j in {0, 2}).
def _position(vertex) -> np.ndarray:
    kind, i, j = vertex
    return np.array([i, j, 1.0 if kind == "f" else 0.0])


def _faces():
    """(ring of polyhedron vertices, outward normal) for the cell's 9 faces."""
    faces = []
    for j in range(2):
        for i in range(2):
            faces.append(([("f", i, j), ("f", i + 1, j), ("f", i + 1, j + 1), ("f", i, j + 1)], (0, 0, 1)))
    faces.append(([("c", 0, 0), ("c", 2, 0), ("c", 2, 2), ("c", 0, 2)], (0, 0, -1)))
    for side in (0, 2):
        faces.append(([("f", side, 0), ("f", side, 1), ("f", side, 2), ("c", side, 2), ("c", side, 0)],
                      (-1 if side == 0 else 1, 0, 0)))
        faces.append(([("f", 0, side), ("f", 1, side), ("f", 2, side), ("c", 2, side), ("c", 0, side)],
                      (0, -1 if side == 0 else 1, 0)))
    return [(_counter_clockwise(ring, np.array(normal, dtype=float)), normal) for ring, normal in faces]


def _counter_clockwise(ring, normal: np.ndarray):
    """The ring sorted counter-clockwise seen from outside (along -normal)."""
    pts = np.array([_position(v) for v in ring])
    centre = pts.mean(axis=0)
    a = np.array([1.0, 0.0, 0.0]) if abs(normal[0]) < 0.5 else np.array([0.0, 1.0, 0.0])
    b = np.cross(normal, a)
    a = np.cross(b, normal)
    angles = [np.arctan2(np.dot(p - centre, b), np.dot(p - centre, a)) for p in pts]
    return [ring[k] for k in np.argsort(angles)]


def _crossing(p, q) -> int | None:
    """Transition edge between two polyhedron vertices, None for the uncrossable fine-coarse edges."""
    if p[0] != q[0]:
        return None
    return _edge_id(p[1:], q[1:], 1 if p[0] == "f" else 2)


def _inside(case: int, vertex) -> bool:
    _, i, j = vertex
    return (case >> (i + 3 * j)) & 1 == 1


def _face_segments(case: int, ring) -> list[tuple[int, int]]:
    inside = [_inside(case, v) for v in ring]
    n = len(ring)
    if all(inside) or not any(inside):
        return []
    segments = []
    for k in range(n):
        if inside[k] and not inside[k - 1]:  # a run of inside vertices starts at k
            end = k
            while inside[(end + 1) % n]:
                end = (end + 1) % n
            entry = _crossing(ring[k - 1], ring[k])
            exit_ = _crossing(ring[end], ring[(end + 1) % n])
            segments.append((exit_, entry))
    assert all(a is not None and b is not None for a, b in segments)
    return segments


def _crossing_position(edge: int) -> np.ndarray:
    """Where a crossing sits on average: its edge's midpoint, the full-resolution face half a cell in
    (the transition width) above the half-resolution face."""
    (i, j), axis, length = TEDGE_START[edge], TEDGE_AXIS[edge], TEDGE_LENGTH[edge]
    p = np.array([i, j, 0.5 if length == 1 else 0.0])
    p[axis] += length / 2
    return p


def _faces_of(edge: int) -> set[int]:
    return {f for f, (ring, _) in enumerate(FACES)
            if any(_crossing(ring[k - 1], ring[k]) == edge for k in range(len(ring)))}


@cache  # many cases share a loop
def _triangulate_loop(loop: tuple[int, ...]) -> list[tuple[int, int, int]]:
    return triangulate_loop(loop, _crossing_position, lambda a, b: bool(EDGE_FACES[a] & EDGE_FACES[b]))


def _triangulate(case: int) -> list[tuple[int, int, int]]:
    segments = [seg for ring, _normal in FACES for seg in _face_segments(case, ring)]
    return [tri for loop in closed_loops(segments) for tri in _triangulate_loop(loop)]


def derive() -> tuple[np.ndarray, np.ndarray]:
    """The (table, counts) pair from first principles: about half a second, so the extension ships its
    result (gpu/derived_tables.py, written by tools/derive_tables.py) and a test re-derives it."""
    table = np.full((512, 3 * MAX_TRIANGLES), -1, dtype=np.int32)
    counts = np.zeros(512, dtype=np.int32)
    for case in range(512):
        tris = _triangulate(case)
        assert len(tris) <= MAX_TRIANGLES, (case, len(tris))
        counts[case] = len(tris)
        flat = [e for tri in tris for e in tri]
        table[case, : len(flat)] = flat
    return table, counts


FACES = _faces()
EDGE_FACES = [_faces_of(e) for e in range(len(_edges))]


@cache
def _build() -> tuple[np.ndarray, np.ndarray]:
    from .derived_tables import TRANSITION_COUNTS, TRANSITION_TABLE
    from .packed_tables import decode

    return decode(TRANSITION_TABLE, (512, 3 * MAX_TRIANGLES)), decode(TRANSITION_COUNTS, (512,))


def __getattr__(name: str):
    """TRANSITION_TABLE and TRANSITION_COUNT, decoded on first use (as in mc_tables.py)."""
    if name in ("TRANSITION_TABLE", "TRANSITION_COUNT"):
        return _build()[name == "TRANSITION_COUNT"]
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
