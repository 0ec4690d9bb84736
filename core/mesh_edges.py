"""The edges of a triangle mesh, as Blender stores them: each distinct vertex pair once (`.edge_verts`)
and, per face corner, the edge from it to the face's next corner (`.corner_edge`). Made with the
chunk's other arrays off Blender's main thread, they let a mesh write skip Blender's own edge pass,
most of the write's time otherwise."""

from __future__ import annotations

import numpy as np


def triangle_edges(triangles: np.ndarray, vertex_count: int) -> tuple[np.ndarray, np.ndarray]:
    """(edges int32 (E, 2), lower vertex first, in (lower, higher) order; corner_edges int32 (3T,))
    of triangles (T, 3) indexing `vertex_count` vertices.

    One sort of one int64 per corner: (lower vertex, higher vertex, corner) packed in its bits, so the
    sorted codes give both the distinct pairs and each corner's place without an argsort (np.unique's
    inverse costs three times the sort)."""
    corners = np.asarray(triangles).reshape(-1, 3)
    count = corners.size
    if count == 0:
        return np.zeros((0, 2), np.int32), np.zeros(0, np.int32)
    start = corners.astype(np.int64)
    end = start[:, (1, 2, 0)]
    lower, higher = np.minimum(start, end).ravel(), np.maximum(start, end).ravel()
    vertex_bits = max(1, int(vertex_count - 1).bit_length())
    corner_bits = max(1, int(count - 1).bit_length())
    if 2 * vertex_bits + corner_bits > 63:  # beyond any mesh Blender writes in one piece: the slow way
        pairs, inverse = np.unique(lower * (1 << vertex_bits) + higher, return_inverse=True)
        edges = np.stack([pairs >> vertex_bits, pairs & ((1 << vertex_bits) - 1)], axis=1)
        return edges.astype(np.int32), inverse.ravel().astype(np.int32)
    code = (((lower << vertex_bits) | higher) << corner_bits) | np.arange(count, dtype=np.int64)
    code.sort()
    pair = code >> corner_bits
    first = np.empty(count, dtype=bool)
    first[0] = True
    np.not_equal(pair[1:], pair[:-1], out=first[1:])
    corner_edges = np.empty(count, dtype=np.int32)
    corner_edges[code & ((1 << corner_bits) - 1)] = np.cumsum(first, dtype=np.int32) - 1
    pairs = pair[first]
    edges = np.empty((len(pairs), 2), dtype=np.int32)
    edges[:, 0] = pairs >> vertex_bits
    edges[:, 1] = pairs & ((1 << vertex_bits) - 1)
    return edges, corner_edges
