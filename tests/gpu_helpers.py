"""Mesh checks shared by the generator tests: join chunks on shared vertices, measure the result."""

from __future__ import annotations

import hashlib

import numpy as np


def join(meshes):
    """One mesh from many chunks, merging vertices whose planet-space positions are equal."""
    positions, normals, triangles, base = [], [], [], 0
    for m in meshes:
        positions.append(m.planet_positions())
        normals.append(m.normals)
        triangles.append(m.triangles.astype(np.int64) + base)
        base += m.vertex_count
    p = np.concatenate(positions)
    unique, inverse = np.unique(np.round(p, 6), axis=0, return_inverse=True)
    return unique, np.concatenate(normals), inverse.ravel()[np.concatenate(triangles)], p


def topology(vertices, triangles):
    edges = np.sort(np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]]), axis=1)
    unique, counts = np.unique(edges, axis=0, return_counts=True)
    return {
        "euler": len(vertices) - len(unique) + len(triangles),
        "boundary_edges": int((counts == 1).sum()),
        "nonmanifold_edges": int((counts > 2).sum()),
    }


def area_volume(vertices, triangles):
    a, b, c = (vertices[triangles[:, i]] for i in range(3))
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1).sum()
    volume = np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0
    return area, volume


def digest(meshes) -> str:
    h = hashlib.sha256()
    for m in meshes:
        h.update(repr(tuple(m.key)).encode())
        for arr in (m.positions, m.normals, m.triangles):
            h.update(np.ascontiguousarray(arr).tobytes())
    return h.hexdigest()


def chunk_boxes(planet, level=0):
    """(x, y, z, nearest, farthest distance of the chunk's box from the centre) for every chunk of a
    level in the planet's bounding cube."""
    size = planet.voxel_size * (16 << level)
    n = int(np.ceil(planet.outer_radius / size)) + 1
    for x in range(-n, n):
        for y in range(-n, n):
            for z in range(-n, n):
                lo = np.array([x, y, z]) * size
                near = np.linalg.norm(np.clip(0, lo, lo + size))
                far = np.linalg.norm(np.maximum(np.abs(lo), np.abs(lo + size)))
                yield x, y, z, near, far
