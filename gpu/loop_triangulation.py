"""Triangulating one closed loop of crossings inside a cell, for the derived marching-cubes tables.

A loop's diagonals are the only edges a cell invents. A diagonal between two crossings on one face of
the cell is a chord of that face, which the neighbouring cell across it may invent too: then four
triangles share the edge and the surface is not a manifold there (a fan from loop[0] does this on
ambiguous faces). So diagonals that stay on a face are ruled out, and among the rest the triangulation
with the best-shaped triangles (at the edge midpoints, where crossings sit on average) is chosen by
dynamic programming over the loop's sub-polygons.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from functools import cache

FACE_CHORD_PENALTY = 1e6


def closed_loops(segments) -> list[tuple[int, ...]]:
    """Chain a cell's face segments (start crossing, end crossing) into closed loops, reversed so they
    run counter-clockwise seen from the outside region (density > 0): the loops come out with the
    inside on their left seen from outside the cell."""
    nxt: dict[int, int] = {}
    for a, b in segments:
        assert a not in nxt, a  # each crossing starts one segment: the faces agree
        nxt[a] = b
    loops = []
    while nxt:
        start = min(nxt)
        loop = [start]
        while nxt[loop[-1]] != start:
            loop.append(nxt[loop[-1]])
        for e in loop:
            del nxt[e]
        loops.append(tuple(reversed(loop)))
    return loops


def _shape_cost(a, b, c) -> float:
    """Sum of squared edges over area: 6.93 for an equilateral triangle, large for slivers."""
    u = (b[0] - a[0], b[1] - a[1], b[2] - a[2])
    v = (c[0] - a[0], c[1] - a[1], c[2] - a[2])
    cross = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
    area = 0.5 * math.sqrt(cross[0] ** 2 + cross[1] ** 2 + cross[2] ** 2)
    w = (c[0] - b[0], c[1] - b[1], c[2] - b[2])
    edges = sum(x * x for x in u) + sum(x * x for x in v) + sum(x * x for x in w)
    return edges / max(area, 1e-9)


def triangulate_loop(loop: Sequence[int], position: Callable[[int], Sequence[float]],
                     share_face: Callable[[int, int], bool]) -> list[tuple[int, int, int]]:
    """Triangles (in the loop's orientation) of the polygon `loop` of crossing ids."""
    n = len(loop)
    pts = [tuple(float(x) for x in position(e)) for e in loop]

    def chord(i: int, j: int) -> float:
        if j - i in (1, n - 1):
            return 0.0  # a side of the loop (a segment on a face), not a diagonal
        return FACE_CHORD_PENALTY if share_face(loop[i], loop[j]) else 0.0

    @cache
    def best(i: int, j: int) -> tuple[float, tuple[tuple[int, int, int], ...]]:
        if j - i < 2:
            return 0.0, ()
        choice = None
        for k in range(i + 1, j):
            cost_a, tris_a = best(i, k)
            cost_b, tris_b = best(k, j)
            cost = cost_a + cost_b + _shape_cost(pts[i], pts[k], pts[j]) + chord(i, k) + chord(k, j)
            if choice is None or cost < choice[0] - 1e-9:
                choice = (cost, tris_a + tris_b + ((i, k, j),))
        return choice

    _, tris = best(0, n - 1)
    return [(loop[i], loop[k], loop[j]) for i, k, j in tris]
