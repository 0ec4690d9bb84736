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


def nonmanifold_vertices(triangles) -> int:
    """Vertices whose surrounding triangles do not form one closed fan (two sheets touching at a point).

    Assumes every edge has exactly two triangles (check topology() first)."""
    t = np.asarray(triangles, dtype=np.int64)
    nxt = np.concatenate([t[:, [1, 2]], t[:, [2, 0]], t[:, [0, 1]]], axis=0)
    centre = np.concatenate([t[:, 0], t[:, 1], t[:, 2]])
    order = np.argsort(centre, kind="stable")
    centre, link = centre[order], nxt[order]
    bounds = np.flatnonzero(np.diff(centre)) + 1
    bad = 0
    for block in np.split(np.arange(len(centre)), bounds):
        following = dict(zip(link[block, 0].tolist(), link[block, 1].tolist()))
        if len(following) != len(block):
            bad += 1
            continue
        start = next(iter(following))
        v, steps = following[start], 1
        while v != start and steps <= len(block):
            v, steps = following[v], steps + 1
        bad += steps != len(block)
    return bad
