"""Bulk mesh writes through the attribute API (about 2.6x faster than foreach_set on vertices/loops,
10x faster than from_pydata). No validate(): the generator's topology is correct by construction."""

from __future__ import annotations

import bpy
import numpy as np

# Blender 4.5 reads a float point attribute "custom_normal" as custom normals ("free" normals): a plain
# attribute write. Before that, normals_split_custom_set_from_vertices does it, several times slower.
FREE_NORMALS = bpy.app.version >= (4, 5, 0)


def fill_mesh(mesh, positions: np.ndarray, normals: np.ndarray, triangles: np.ndarray,
              point_floats: dict[str, np.ndarray] | None = None) -> None:
    """Replace mesh geometry with a triangle mesh; normals become custom (gradient) normals;
    point_floats become float point attributes (e.g. height for the material)."""
    mesh.clear_geometry()
    nv, nt = len(positions), len(triangles)
    if nv == 0 or nt == 0:
        return
    mesh.vertices.add(nv)
    mesh.loops.add(3 * nt)
    mesh.polygons.add(nt)
    mesh.attributes["position"].data.foreach_set("vector", np.ascontiguousarray(positions, np.float32).ravel())
    mesh.attributes[".corner_vert"].data.foreach_set("value", np.ascontiguousarray(triangles, np.int32).ravel())
    mesh.polygons.foreach_set("loop_start", np.arange(0, 3 * nt, 3, dtype=np.int32))
    for name, values in (point_floats or {}).items():
        attr = mesh.attributes.get(name) or mesh.attributes.new(name, "FLOAT", "POINT")
        attr.data.foreach_set("value", np.ascontiguousarray(values, np.float32))
    normals = np.ascontiguousarray(normals, np.float32)
    if FREE_NORMALS:
        attr = mesh.attributes.new("custom_normal", "FLOAT_VECTOR", "POINT")
        attr.data.foreach_set("vector", normals.ravel())
        mesh.update()
    else:
        mesh.update()
        mesh.normals_split_custom_set_from_vertices(normals)
