"""Write baked (welded) planet meshes as permanent objects, optionally with xatlas UVs.

A bake stands alone: its objects sit in world space where the planet was (not parented to it), with
their own copies of the planet's materials and ocean, carrying none of the planet's tags, so nothing
the planet does later (a refresh, a clear, its deletion) touches them."""

from __future__ import annotations

import bpy
import numpy as np

from ..core.attributes import surface_height_slope
from ..core.ownership import BAKED_PROP, MATERIAL_ROLE_PROP, SHELL_PROP, SHELL_ROLE_PROP, UID_PROP
from .mesh_writer import fill_mesh


def conversion_name(planet_obj) -> str:
    """The name of a new conversion's collection (and the prefix of everything in it): "<planet> Mesh",
    or "<planet> Mesh 2", 3, ... while an earlier conversion keeps the name, so copies never mix."""
    base = f"{planet_obj.name} Mesh"
    name, n = base, 1
    while name in bpy.data.collections or name in bpy.data.objects:
        n += 1
        name = f"{base} {n}"
    return name


def baked_collection(planet_obj, name: str):
    coll = bpy.data.collections.new(name)
    coll[BAKED_PROP] = planet_obj.planet.uid
    (planet_obj.users_collection or (bpy.context.scene.collection,))[0].children.link(coll)
    planet_obj.planet.converted_collection = coll
    return coll


def _layer_collections(layer, coll):
    """The view layer's layer collections of `coll` (a collection can be linked in several places)."""
    if layer.collection == coll:
        yield layer
    for child in layer.children:
        yield from _layer_collections(child, coll)


def hide_conversion(coll, how: str) -> None:
    """Hide a conversion's collection, so only one planet shows: "HIDE" disables it in viewports and
    renders, "EXCLUDE" excludes it from every view layer (Blender's own two ways; the outliner undoes
    either)."""
    if how == "EXCLUDE":
        for scene in bpy.data.scenes:
            for view_layer in scene.view_layers:
                for layer in _layer_collections(view_layer.layer_collection, coll):
                    layer.exclude = True
    else:
        coll.hide_viewport = coll.hide_render = True


def remove_conversion(coll) -> None:
    """Remove a conversion the artist asked to replace: its objects, and the meshes, materials and
    baked images only it used (its own copies), then the collection. Nothing else is touched."""
    objects = list(coll.all_objects)
    meshes = {o.data for o in objects if o.type == "MESH" and o.data is not None and o.data.users <= 1}
    materials = {m for me in meshes for m in me.materials if m is not None}
    images = {n.image for m in materials if m.node_tree is not None for n in m.node_tree.nodes
              if n.type == "TEX_IMAGE" and n.image is not None}
    bpy.data.batch_remove(objects + list(meshes) + list(coll.children_recursive) + [coll])
    unused = [m for m in materials if m.users == 0]
    if unused:
        bpy.data.batch_remove(unused)
    unused = [i for i in images if i.users == 0]
    if unused:
        bpy.data.batch_remove(unused)


def standalone_copy(data, name: str):
    """A copy of a planet's material or mesh that no planet operation finds: the planet's tags go."""
    copy = data.copy()
    copy.name = name
    for tag in (UID_PROP, MATERIAL_ROLE_PROP, SHELL_PROP, SHELL_ROLE_PROP):
        if tag in copy:
            del copy[tag]
    if isinstance(copy, bpy.types.Material) and copy.node_tree is not None:
        for node in copy.node_tree.nodes:
            if node.type == "TEX_COORD":
                node.object = None  # a bake's own space is planet space: it needs no planet to shade
    return copy


def baked_material(planet_obj, prefix: str):
    """The bake's own copy of the planet's surface material (made once per bake)."""
    from ..material import surface as material

    return standalone_copy(material.surface_material(planet_obj), f"{prefix} Surface")


def write_baked_shells(planet_obj, collection) -> list:
    """Standalone copies of the planet's ocean, atmosphere and clouds in the bake's collection, so the
    converted planet renders as the live one did."""
    from ..material.shells import shell_objects

    copies = []
    prefix = collection.name
    for shell in shell_objects(planet_obj.planet):
        label = shell.name.removeprefix(planet_obj.name).strip() or "Shell"
        mesh = standalone_copy(shell.data, f"{prefix} {label}")
        mesh.materials.clear()
        for mat in shell.data.materials:
            mesh.materials.append(standalone_copy(mat, f"{prefix} {label}") if mat else None)
        obj = bpy.data.objects.new(f"{prefix} {label}", mesh)
        obj.matrix_world = shell.matrix_world.copy()
        collection.objects.link(obj)
        copies.append(obj)
    return copies


def write_baked(planet_obj, collection, name: str, welded, planet, uvs: bool, material) -> bpy.types.Object:
    """A mesh object for one welded mesh, where the planet is, with the bake's material."""
    planet_positions, normals, triangles = welded.positions, welded.normals, welded.triangles
    positions = planet_positions.astype(np.float32)
    uv = None
    if uvs:
        import xatlas

        vmapping, triangles, uv = xatlas.parametrize(positions, triangles.astype(np.uint32))
        planet_positions, positions, normals = planet_positions[vmapping], positions[vmapping], normals[vmapping]
    mesh = bpy.data.meshes.new(name)
    height, slope = surface_height_slope(planet_positions, normals, planet)  # planet space, as regions do
    del planet_positions
    fill_mesh(mesh, positions, normals, np.asarray(triangles, np.int32), {"height": height, "slope": slope})
    if uv is not None:
        layer = mesh.uv_layers.new(name="UVMap")
        layer.data.foreach_set("uv", uv[np.asarray(triangles).ravel()].astype(np.float32).ravel())
    mesh.materials.append(material)
    obj = bpy.data.objects.new(name, mesh)
    obj[BAKED_PROP] = planet_obj.planet.uid  # which planet it came from; nothing removes it by this
    obj.matrix_world = planet_obj.matrix_world.copy()
    collection.objects.link(obj)
    return obj


def bake_base_colour(context, obj, size: int, samples: int = 4) -> bpy.types.Image:
    """Cycles-bake the object's base colour into a new image through its UVs, for export. The object
    gets its own copy of the material with the image wired in, so the live planet is untouched."""
    scene = context.scene
    mat = obj.data.materials[0].copy()
    mat.name = f"{obj.name} Material"
    obj.data.materials[0] = mat
    image = bpy.data.images.new(f"{obj.name} Base Color", size, size)
    nodes = mat.node_tree.nodes
    node = nodes.new("ShaderNodeTexImage")
    node.image = image
    nodes.active = node  # Cycles bakes into the active image node
    engine, old_samples = scene.render.engine, scene.cycles.samples
    scene.render.engine, scene.cycles.samples = "CYCLES", samples
    selected = [o for o in context.view_layer.objects if o.select_get()]
    active = context.view_layer.objects.active
    try:
        for o in selected:
            o.select_set(False)
        obj.select_set(True)
        context.view_layer.objects.active = obj
        bpy.ops.object.bake(type="DIFFUSE", pass_filter={"COLOR"}, margin=4)
    finally:
        obj.select_set(False)
        for o in selected:
            o.select_set(True)
        context.view_layer.objects.active = active
        scene.render.engine, scene.cycles.samples = engine, old_samples
    image.pack()
    return image
