"""Write a planet's shown chunks into its region objects (main thread only)."""

from __future__ import annotations

import time

from ..core.regions import merge_pieces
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
    left = set()
    written = 0
    order = sorted(r for r in regions if r in wanted)
    if deadline is None:  # all of them now: derive the new chunks' pieces in one pass
        stream.pieces_of([k for r in order for k in wanted[r]])
    for region in order:
        if deadline is not None and written and time.perf_counter() > deadline:
            left.add(region)  # at least one region per call, so a slow tick still makes progress
            continue
        written += 1
        obj = region_object(planet_obj, collection, region, existing)
        pos, nrm, tri, floats = merge_pieces(stream.pieces_of(sorted(wanted[region])))
        fill_mesh(obj.data, pos, nrm, tri, floats)
        _assign_material(planet_obj, obj)
    return left


def _assign_material(planet_obj, obj) -> None:
    from .. import material

    mat = material.surface_material(planet_obj)
    if not obj.data.materials:
        obj.data.materials.append(mat)
    elif obj.data.materials[0] != mat:
        obj.data.materials[0] = mat
