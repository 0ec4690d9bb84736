"""Region objects: one mesh object per region of chunks, parented to the planet Empty, in one collection
per planet. Meshes are refilled in place; removals go through bpy.data.batch_remove (cheap, unlike
removing objects one by one, whose cost grows with the scene)."""

from __future__ import annotations

import bpy

from ..core.ownership import (
    MATERIAL_POINTERS,
    MATERIAL_ROLE_PROP,
    REGION_PROP,
    SHELL_POINTERS,
    SHELL_PROP,
    SHELL_ROLE_PROP,
    STAGED_PROP,
    UID_PROP,
)
from ..core.regions import RegionKey, region_label, region_origin


def chunk_collection(planet_obj, create: bool = True):
    """The planet's chunk collection (PlanetProperties.chunk_collection), made on first use.

    The uid tag stays on it so what a deleted planet left behind can still be found and removed."""
    props = planet_obj.planet
    if props.chunk_collection is not None or not create:
        return props.chunk_collection
    coll = bpy.data.collections.new(f"{planet_obj.name} Chunks")
    coll[UID_PROP] = props.uid
    parents = planet_obj.users_collection or (bpy.context.scene.collection,)
    parents[0].children.link(coll)
    props.chunk_collection = coll
    return coll


def adopt_tagged_data(planet_obj) -> None:
    """Point a planet from a file that predates the pointers at the data tagged with its uid."""
    props = planet_obj.planet
    if props.chunk_collection is None:
        props.chunk_collection = next((c for c in bpy.data.collections if c.get(UID_PROP) == props.uid), None)
    for pointer in SHELL_POINTERS:
        if getattr(props, pointer) is None:
            found = (o for o in bpy.data.objects if o.get(SHELL_PROP) == props.uid
                     and o.get(SHELL_ROLE_PROP, "ocean_object") == pointer)
            setattr(props, pointer, next(found, None))
    for role, pointer in MATERIAL_POINTERS.items():
        if getattr(props, pointer) is None:
            found = (m for m in bpy.data.materials if m.get(UID_PROP) == props.uid
                     and m.get(MATERIAL_ROLE_PROP) == role)
            setattr(props, pointer, next(found, None))


def region_objects(planet_obj) -> dict[str, bpy.types.Object]:
    """Existing region objects of a planet, by region label (also after a file load)."""
    coll = planet_obj.planet.chunk_collection
    if coll is None:
        return {}
    return {o[REGION_PROP]: o for o in coll.objects if REGION_PROP in o and o.parent == planet_obj}


def region_object(planet_obj, collection, region: RegionKey, existing: dict, voxel_size: float, mesh=None):
    """The region's object, made (with `mesh`, else a new empty one) where it has none yet, placed at
    the region's origin for `voxel_size`: the voxel size its chunks were built with (the render one
    during renders), never the panel's viewport value."""
    label = region_label(region)
    origin = region_origin(region, voxel_size)
    obj = existing.get(label)
    if obj is not None:
        # The label names lattice coordinates; with another voxel size they sit elsewhere.
        if tuple(obj.location) != tuple(origin):
            obj.location = origin
        return obj
    name = f"{planet_obj.name}.{label}"
    if mesh is None:
        mesh = bpy.data.meshes.new(name)
        mesh[UID_PROP] = planet_obj.planet.uid
    obj = bpy.data.objects.new(name, mesh)
    obj[UID_PROP] = planet_obj.planet.uid
    obj[REGION_PROP] = label
    obj.location = origin
    obj.parent = planet_obj
    collection.objects.link(obj)
    existing[label] = obj
    return obj


def remove_objects(objects) -> None:
    """Remove objects and their meshes in one batch, leaving no orphan data."""
    objects = [o for o in objects if o is not None]
    meshes = [o.data for o in objects if o.data is not None and o.data.users <= 1]
    if objects or meshes:
        bpy.data.batch_remove(objects + meshes)


def remove_staged_meshes(names=None) -> None:
    """Remove meshes the look-ahead filled but did not show yet: those named, or all of them."""
    if names is None:
        meshes = [m for m in bpy.data.meshes if m.get(STAGED_PROP)]
    else:
        meshes = [m for n in names if (m := bpy.data.meshes.get(n)) is not None and m.get(STAGED_PROP)]
    if meshes:
        bpy.data.batch_remove(meshes)


def remove_planet_chunks(planet_obj) -> int:
    """Remove every region object, mesh and the chunk collection of a planet. Returns objects removed."""
    objects = list(region_objects(planet_obj).values())
    remove_objects(objects)
    uid, coll = planet_obj.planet.uid, planet_obj.planet.chunk_collection
    stray = [m for m in bpy.data.meshes if m.get(UID_PROP) == uid and (m.users == 0 or m.get(STAGED_PROP))]
    if stray or coll is not None:
        bpy.data.batch_remove(stray + ([coll] if coll is not None else []))
    return len(objects)


def remove_planet_data(uid: str) -> None:
    """Everything a deleted planet left behind: chunks, its ocean, its materials. Nothing points at
    them any more (the planet is gone), so they are found by the uid tag they were made with."""
    objects = [o for o in bpy.data.objects if o.get(UID_PROP) == uid and REGION_PROP in o]
    remove_objects(objects)
    stray = [m for m in bpy.data.meshes if m.get(UID_PROP) == uid and (m.users == 0 or m.get(STAGED_PROP))]
    colls = [c for c in bpy.data.collections if c.get(UID_PROP) == uid]
    if stray or colls:
        bpy.data.batch_remove(stray + colls)
    oceans = [o for o in bpy.data.objects if o.get(SHELL_PROP) == uid]
    meshes = [o.data for o in oceans if o.data is not None and o.data.users <= 1]
    materials = [m for m in bpy.data.materials if m.get(UID_PROP) == uid]
    if oceans or meshes or materials:
        bpy.data.batch_remove(oceans + meshes + materials)
