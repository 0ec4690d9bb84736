"""Spheres the planet wears around its terrain: the ocean at sea level, the atmosphere and the clouds.

Each is an object parented to the planet Empty (so it follows the planet), pointed at by the planet's
settings, tagged with the planet's uid (so it is found once the planet is deleted) and scaled, never
rebuilt, when the radius or its height changes.
"""

from __future__ import annotations

import bmesh
import bpy
import numpy as np

from ..core.ownership import SHELL_POINTERS, SHELL_PROP, SHELL_ROLE_PROP

SPHERE_SEGMENTS, SPHERE_RINGS = 192, 96  # smooth at the limb from orbit, where the air and clouds glow
_unit_sphere: tuple | None = None  # (vertex positions, corner vertices, face starts) of the unit sphere


def _sphere_arrays() -> tuple:
    """The unit UV sphere's arrays, made with bmesh once per process: bmesh takes about a second for
    this sphere, and every new planet wears three."""
    global _unit_sphere
    if _unit_sphere is None:
        bm = bmesh.new()
        bmesh.ops.create_uvsphere(bm, u_segments=SPHERE_SEGMENTS, v_segments=SPHERE_RINGS, radius=1.0)
        mesh = bpy.data.meshes.new("unit sphere")
        bm.to_mesh(mesh)
        bm.free()
        positions = np.zeros(len(mesh.vertices) * 3, np.float32)
        corners = np.zeros(len(mesh.loops), np.int32)
        starts = np.zeros(len(mesh.polygons), np.int32)
        mesh.vertices.foreach_get("co", positions)
        mesh.loops.foreach_get("vertex_index", corners)
        mesh.polygons.foreach_get("loop_start", starts)
        bpy.data.meshes.remove(mesh)
        _unit_sphere = (positions, corners, starts)
    return _unit_sphere


def sphere_mesh(name: str):
    """A new smooth-shaded unit UV sphere mesh."""
    positions, corners, starts = _sphere_arrays()
    mesh = bpy.data.meshes.new(name)
    mesh.vertices.add(len(positions) // 3)
    mesh.loops.add(len(corners))
    mesh.polygons.add(len(starts))
    mesh.vertices.foreach_set("co", positions)
    mesh.loops.foreach_set("vertex_index", corners)
    mesh.polygons.foreach_set("loop_start", starts)
    mesh.update()  # derives the edges
    mesh.shade_smooth()
    return mesh


def shell_objects(props) -> list:
    """The planet's shells that exist."""
    return [obj for obj in (getattr(props, pointer) for pointer in SHELL_POINTERS) if obj is not None]


def ensure_shell(planet_obj, pointer: str, label: str, material, radius: float):
    """The planet's shell at `pointer`, created if missing, scaled to `radius`."""
    props = planet_obj.planet
    obj = getattr(props, pointer)
    if obj is None:
        name = f"{planet_obj.name} {label}"
        mesh = sphere_mesh(name)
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

