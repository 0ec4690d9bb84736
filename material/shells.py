"""Spheres the planet wears around its terrain: the ocean at sea level, the atmosphere and the clouds.

Each is an object parented to the planet Empty (so it follows the planet), pointed at by the planet's
settings, tagged with the planet's uid (so it is found once the planet is deleted) and scaled, never
rebuilt, when the radius or its height changes.
"""

from __future__ import annotations

import bmesh
import bpy

from ..core.ownership import SHELL_POINTERS, SHELL_PROP, SHELL_ROLE_PROP


def shell_objects(props) -> list:
    """The planet's shells that exist."""
    return [obj for obj in (getattr(props, pointer) for pointer in SHELL_POINTERS) if obj is not None]


def ensure_shell(planet_obj, pointer: str, label: str, material, radius: float):
    """The planet's shell at `pointer`, created if missing, scaled to `radius`."""
    props = planet_obj.planet
    obj = getattr(props, pointer)
    if obj is None:
        name = f"{planet_obj.name} {label}"
        mesh = bpy.data.meshes.new(name)
        bm = bmesh.new()
        bmesh.ops.create_uvsphere(bm, u_segments=192, v_segments=96, radius=1.0)
        for face in bm.faces:
            face.smooth = True
        bm.to_mesh(mesh)
        bm.free()
        obj = bpy.data.objects.new(name, mesh)
        obj[SHELL_PROP] = props.uid  # finds it once the planet is deleted (scene/handlers.py)
        obj[SHELL_ROLE_PROP] = pointer
        setattr(props, pointer, obj)
        obj.parent = planet_obj
        (planet_obj.users_collection or (bpy.context.scene.collection,))[0].objects.link(obj)
        mesh.materials.append(material)
        if props.converted:  # a converted planet's live parts stay hidden until it is restored
            obj.hide_viewport = obj.hide_render = True
    if tuple(obj.scale) != (radius, radius, radius):
        obj.scale = (radius, radius, radius)
    return obj


def remove_shell(planet_obj, pointer: str) -> None:
    obj = getattr(planet_obj.planet, pointer)
    if obj is None:
        return
    mesh = obj.data
    bpy.data.objects.remove(obj)
    if mesh is not None and mesh.users == 0:
        bpy.data.meshes.remove(mesh)

