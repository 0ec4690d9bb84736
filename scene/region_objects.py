"""Region objects: one mesh object per region of chunks, parented to the planet Empty, in one collection
per planet. Meshes are refilled in place; removals go through bpy.data.batch_remove (cheap, unlike
removing objects one by one, whose cost grows with the scene)."""

from __future__ import annotations

import bpy

from ..core.regions import RegionKey

UID_PROP = "voxel_planet_uid"
REGION_PROP = "voxel_planet_region"
STAGED_PROP = "voxel_planet_staged"  # a mesh filled ahead for a region, not shown yet (scene_writer.py)


def chunk_collection(planet_obj, create: bool = True):
    name = f"{planet_obj.name} Chunks"
    for coll in bpy.data.collections:
        if coll.get(UID_PROP) == planet_obj.planet.uid:
            return coll
    if not create:
        return None
    coll = bpy.data.collections.new(name)
    coll[UID_PROP] = planet_obj.planet.uid
    parents = planet_obj.users_collection or (bpy.context.scene.collection,)
    parents[0].children.link(coll)
    return coll


def region_objects(uid: str) -> dict[str, bpy.types.Object]:
    """Existing region objects of a planet, by region label (also after a file load)."""
    return {o[REGION_PROP]: o for o in bpy.data.objects if o.get(UID_PROP) == uid and REGION_PROP in o}


def region_object(planet_obj, collection, region: RegionKey, existing: dict, mesh=None):
    """The region's object, made (with `mesh`, else a new empty one) where it has none yet."""
    obj = existing.get(region.label)
    if obj is not None:
        # The label names lattice coordinates; with another voxel size they sit elsewhere.
        origin = region.origin(planet_obj.planet.voxel_size)
        if tuple(obj.location) != tuple(origin):
            obj.location = origin
        return obj
    name = f"{planet_obj.name}.{region.label}"
    if mesh is None:
        mesh = bpy.data.meshes.new(name)
        mesh[UID_PROP] = planet_obj.planet.uid
    obj = bpy.data.objects.new(name, mesh)
    obj[UID_PROP] = planet_obj.planet.uid
    obj[REGION_PROP] = region.label
    obj.location = region.origin(planet_obj.planet.voxel_size)
    obj.parent = planet_obj
    collection.objects.link(obj)
    existing[region.label] = obj
    return obj


def remove_objects(objects) -> None:
    """Remove objects and their meshes in one batch, leaving no orphan data."""
    objects = [o for o in objects if o is not None]
    meshes = [o.data for o in objects if o.data is not None and o.data.users <= 1]
    if objects or meshes:
        bpy.data.batch_remove(objects + meshes)


def remove_planet_chunks(uid: str) -> int:
    """Remove every region object, mesh and the chunk collection of a planet. Returns objects removed."""
    objects = list(region_objects(uid).values())
    remove_objects(objects)
    stray = [m for m in bpy.data.meshes if m.get(UID_PROP) == uid and (m.users == 0 or m.get(STAGED_PROP))]
    colls = [c for c in bpy.data.collections if c.get(UID_PROP) == uid]
    if stray or colls:
        bpy.data.batch_remove(stray + colls)
    return len(objects)


def remove_planet_data(uid: str) -> None:
    """Everything a deleted planet left behind: chunks, its ocean, its materials."""
    from ..material.ocean import OCEAN_PROP

    remove_planet_chunks(uid)
    oceans = [o for o in bpy.data.objects if o.get(OCEAN_PROP) == uid]
    meshes = [o.data for o in oceans if o.data is not None and o.data.users <= 1]
    materials = [m for m in bpy.data.materials if m.get(UID_PROP) == uid]
    if oceans or meshes or materials:
        bpy.data.batch_remove(oceans + meshes + materials)
