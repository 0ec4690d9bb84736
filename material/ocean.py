"""The optional ocean: a sphere at sea level, parented to the planet, with a water material. It is
scaled, not rebuilt, when the radius or sea level changes."""

from __future__ import annotations

import bmesh
import bpy

from . import surface as material

OCEAN_PROP = "voxel_planet_ocean"


def ocean_object(planet_obj):
    """The planet's ocean sphere (PlanetProperties.ocean_object), or None."""
    return planet_obj.planet.ocean_object


def update_ocean(planet_obj) -> None:
    """Create, resize or remove the ocean to match the planet's settings."""
    props = planet_obj.planet
    obj = ocean_object(planet_obj)
    if not props.ocean:
        if obj is not None:
            mesh = obj.data
            bpy.data.objects.remove(obj)
            if mesh.users == 0:
                bpy.data.meshes.remove(mesh)
        return
    if obj is None:
        mesh = bpy.data.meshes.new(f"{planet_obj.name} Ocean")
        bm = bmesh.new()
        bmesh.ops.create_uvsphere(bm, u_segments=128, v_segments=64, radius=1.0)
        for face in bm.faces:
            face.smooth = True
        bm.to_mesh(mesh)
        bm.free()
        obj = bpy.data.objects.new(f"{planet_obj.name} Ocean", mesh)
        obj[OCEAN_PROP] = props.uid  # finds it once the planet is deleted (scene/handlers.py)
        props.ocean_object = obj
        obj.parent = planet_obj
        (planet_obj.users_collection or (bpy.context.scene.collection,))[0].objects.link(obj)
        mesh.materials.append(material.ocean_material(planet_obj))
    level = props.radius + props.ocean_level
    obj.scale = (level, level, level)
    material.ocean_material(planet_obj, tuple(props.ocean_color), props.ocean_emission)
