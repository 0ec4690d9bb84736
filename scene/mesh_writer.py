"""Bulk mesh writes through the attribute API (much faster than foreach_set on vertices and loops, and
than from_pydata: docs/performance.md). No validate(): the generator's topology is correct by
construction."""

from __future__ import annotations

import numpy as np

# Face offsets have no attribute: polygons.foreach_set("loop_start") takes a Python list faster than
# an int64 array, so the starts of every triangle mesh up to this many faces are kept as one list and
# sliced. Beyond it (bakes) an int32 array goes as fast as a fresh list, without the list's 40 bytes a
# face, which a bake of millions of triangles would hold at its peak (docs/performance.md).
CACHED_FACES = 1 << 18
_loop_starts: list[int] = []


def triangle_loop_starts(count: int) -> list[int] | np.ndarray:
    """[0, 3, 6, ...]: the first corner of each of `count` triangles, as a list (see CACHED_FACES)."""
    global _loop_starts
    if count > CACHED_FACES:
        return np.arange(0, 3 * count, 3, dtype=np.int32)
    if count > len(_loop_starts):
        _loop_starts = list(range(0, 3 * max(count, 2 * len(_loop_starts), 1024), 3))[:CACHED_FACES]
    return _loop_starts[:count]


def fill_mesh(mesh, positions: np.ndarray, normals: np.ndarray, triangles: np.ndarray,
              point_floats: dict[str, np.ndarray] | None = None, edges: np.ndarray | None = None,
              corner_edges: np.ndarray | None = None) -> None:
    """Replace mesh geometry with a triangle mesh; normals become custom (gradient) normals;
    point_floats become float point attributes (e.g. height for the material). edges and corner_edges
    (core.mesh_edges.triangle_edges), where given, are written as they are, so mesh.update() skips
    its edge pass (most of a write's time otherwise)."""
    mesh.clear_geometry()
    nv, nt = len(positions), len(triangles)
    if nv == 0 or nt == 0:
        return
    mesh.vertices.add(nv)
    if edges is not None:
        mesh.edges.add(len(edges))
    mesh.loops.add(3 * nt)
    mesh.polygons.add(nt)
    mesh.attributes["position"].data.foreach_set("vector", np.ascontiguousarray(positions, np.float32).ravel())
    mesh.attributes[".corner_vert"].data.foreach_set("value", np.ascontiguousarray(triangles, np.int32).ravel())
    if edges is not None:
        mesh.attributes[".edge_verts"].data.foreach_set("value", np.ascontiguousarray(edges, np.int32).ravel())
        mesh.attributes[".corner_edge"].data.foreach_set("value", np.ascontiguousarray(corner_edges, np.int32))
    mesh.polygons.foreach_set("loop_start", triangle_loop_starts(nt))
    for name, values in (point_floats or {}).items():
        attr = mesh.attributes.get(name) or mesh.attributes.new(name, "FLOAT", "POINT")
        attr.data.foreach_set("value", np.ascontiguousarray(values, np.float32))
    # Blender (4.5+) reads a float point attribute "custom_normal" as custom ("free") normals.
    attr = mesh.attributes.new("custom_normal", "FLOAT_VECTOR", "POINT")
    attr.data.foreach_set("vector", np.ascontiguousarray(normals, np.float32).ravel())
    mesh.update()


def fill_region_mesh(mesh, region) -> None:
    """fill_mesh with a core.regions.RegionMesh, its edges included."""
    fill_mesh(mesh, region.positions, region.normals, region.triangles, region.floats, region.edges,
              region.corner_edges)
