"""Write a planet's shown chunks into its region objects (main thread only)."""

from __future__ import annotations

import time

from ..core.attributes import surface_height, surface_slope
from ..core.regions import merge_meshes
from .mesh_writer import fill_mesh
from .region_objects import chunk_collection, region_object, region_objects, remove_objects


def write_regions(planet_obj, stream, touched: set, deadline: float | None = None) -> set:
    """Rewrite the touched regions (all of them after a reset); returns the ones left for later when
    the deadline (a perf_counter time) passed."""
    if not touched and not stream.rewrite_all:
        return set()
    from .. import ocean

    ocean.update_ocean(planet_obj)  # follows radius edits, which rebuild (touch) every region
    existing = region_objects(stream.uid)
    wanted = stream.by_region
    regions = set(touched)
    if stream.rewrite_all:
        regions |= set(wanted)
    labels = {r.label for r in regions}
    if stream.rewrite_all:
        labels |= set(existing)
        stream.rewrite_all = False
    wanted_labels = {r.label for r in wanted}
    stale = [label for label in labels if label in existing and label not in wanted_labels]
    remove_objects([existing.pop(label) for label in stale])
    collection = chunk_collection(planet_obj)
    planet = stream.settings
    left = set()
    written = 0
    for region in sorted(r for r in regions if r in wanted):
        if deadline is not None and written and time.perf_counter() > deadline:
            left.add(region)  # at least one region per call, so a slow tick still makes progress
            continue
        written += 1
        obj = region_object(planet_obj, collection, region, existing)
        origin = region.origin(planet.voxel_size)
        pos, nrm, tri = merge_meshes([stream.chunks[k] for k in sorted(wanted[region])], origin)
        fill_mesh(obj.data, pos, nrm, tri, {"height": surface_height(pos, origin, planet),
                                            "slope": surface_slope(pos, nrm, origin)})
        _assign_material(planet_obj, obj)
    return left


def _assign_material(planet_obj, obj) -> None:
    from .. import material

    mat = material.surface_material(planet_obj)
    if not obj.data.materials:
        obj.data.materials.append(mat)
    elif obj.data.materials[0] != mat:
        obj.data.materials[0] = mat
