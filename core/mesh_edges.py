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
    corners = np.ascontiguousarray(triangles, dtype=np.int32).reshape(-1, 3)
    count = corners.size
    if count == 0:
        return np.zeros((0, 2), np.int32), np.zeros(0, np.int32)
    following = np.empty_like(corners)
    following[:, :2], following[:, 2] = corners[:, 1:], corners[:, 0]
    lower = np.minimum(corners, following).ravel()
    higher = np.maximum(corners, following, out=following).ravel()
    vertex_bits = max(1, int(vertex_count - 1).bit_length())
    corner_bits = max(1, int(count - 1).bit_length())
    if 2 * vertex_bits + corner_bits > 63:  # beyond any mesh Blender writes in one piece: the slow way
        pairs, inverse = np.unique(lower.astype(np.int64) * (1 << vertex_bits) + higher, return_inverse=True)
        edges = np.stack([pairs >> vertex_bits, pairs & ((1 << vertex_bits) - 1)], axis=1)
        return edges.astype(np.int32), inverse.ravel().astype(np.int32)
    code = lower.astype(np.int64)  # built in place: each temporary costs page faults on a large mesh
    code <<= vertex_bits
    code |= higher
    code <<= corner_bits
    code |= np.arange(count, dtype=np.int64)
    code.sort()
    corner = (code & ((1 << corner_bits) - 1)).astype(np.int32)
    code >>= corner_bits  # now the sorted pairs
    first = np.empty(count, dtype=bool)
    first[0] = True
    np.not_equal(code[1:], code[:-1], out=first[1:])
    edge_ids = np.cumsum(first, dtype=np.int32)
    edge_ids -= 1
    corner_edges = np.empty(count, dtype=np.int32)
    corner_edges[corner] = edge_ids
    pairs = code[first]
    edges = np.empty((len(pairs), 2), dtype=np.int32)
    edges[:, 0] = pairs >> vertex_bits
    edges[:, 1] = pairs & ((1 << vertex_bits) - 1)
    return edges, corner_edges
