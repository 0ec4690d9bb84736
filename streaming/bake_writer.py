"""Write baked (welded) planet meshes as permanent objects, optionally with xatlas UVs."""

from __future__ import annotations

import bpy
import numpy as np

from ..core.attributes import surface_height, surface_slope
from .mesh_writer import fill_mesh

BAKED_PROP = "voxel_planet_baked"


def baked_collection(planet_obj):
    name = f"{planet_obj.name} Baked"
    coll = bpy.data.collections.new(name)
    coll[BAKED_PROP] = planet_obj.planet.uid
    (planet_obj.users_collection or (bpy.context.scene.collection,))[0].children.link(coll)
    return coll


def write_baked(planet_obj, collection, name: str, welded, planet, uvs: bool) -> bpy.types.Object:
    """A mesh object for one welded mesh, parented to the planet, with the planet's material."""
    from .. import material

    origin = np.zeros(3)
    positions = welded.positions.astype(np.float32)
    normals, triangles = welded.normals, welded.triangles
    uv = None
    if uvs:
        import xatlas

        vmapping, triangles, uv = xatlas.parametrize(positions, triangles.astype(np.uint32))
        positions, normals = positions[vmapping], normals[vmapping]
    mesh = bpy.data.meshes.new(name)
    fill_mesh(mesh, positions, normals, triangles.astype(np.int32),
              {"height": surface_height(positions, origin, planet), "slope": surface_slope(positions, normals, origin)})
    if uv is not None:
        layer = mesh.uv_layers.new(name="UVMap")
        layer.data.foreach_set("uv", uv[np.asarray(triangles).ravel()].astype(np.float32).ravel())
    mesh.materials.append(material.surface_material(planet_obj))
    obj = bpy.data.objects.new(name, mesh)
    obj[BAKED_PROP] = planet_obj.planet.uid
    obj.parent = planet_obj
    collection.objects.link(obj)
    return obj
