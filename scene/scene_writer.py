"""Write a planet's shown chunks into its region objects, a region at a time (main thread only)."""

from __future__ import annotations

import time

import bpy

from ..core.ownership import STAGED_PROP
from ..core.regions import merge_pieces, region_label
from .mesh_writer import fill_region_mesh
from .region_objects import (
    chunk_collection,
    region_object,
    region_objects,
    remove_objects,
    remove_staged_meshes,
)


def write_regions(planet_obj, stream, touched: set) -> None:
    """Rewrite the touched regions (all of them after a reset), all now."""
    write = RegionWrite(planet_obj, stream, touched, all_now=True)
    for region in write.order:
        write.write(region)
    write.finish(left=set(), written=len(write.order))


class RegionWrite:
    """One call's region writes, region by region, so a caller with a time budget (a live tick,
    write_budget.py) decides which go now: the objects of regions no longer shown are removed at the
    start, and `order` holds the regions to write."""

    def __init__(self, planet_obj, stream, touched: set, all_now: bool) -> None:
        self.planet_obj, self.stream = planet_obj, stream
        self.existing = existing = region_objects(planet_obj)
        wanted = stream.by_region
        regions = set(touched)
        if stream.rewrite_all:
            regions |= set(wanted)
        labels = {region_label(r) for r in regions}
        if stream.rewrite_all:
            labels |= set(existing)
            stream.rewrite_all = False
        wanted_labels = {region_label(r) for r in wanted}
        stale = [label for label in labels if label in existing and label not in wanted_labels]
        remove_objects([existing.pop(label) for label in stale])
        self.collection = chunk_collection(planet_obj)
        self.order = sorted(r for r in regions if r in wanted)
        self.staged = {r: m for r in self.order if (m := _take_staged(stream, r)) is not None}
        if all_now:  # derive the new chunks' pieces in one pass
            stream.pieces_of([k for r in self.order if r not in self.staged for k in wanted[r]])
        self.replaced = []
        self.material = planet_obj.planet.surface_material  # the look made it (material/look.py), or none

    def write(self, region) -> tuple[int, float] | None:
        """Write one region; returns (triangles, seconds) of a mesh filled, None for a staged swap."""
        stream, staged = self.stream, self.staged.get(region)
        obj = region_object(self.planet_obj, self.collection, region, self.existing, stream.settings.voxel_size,
                            staged)
        filled = None
        if staged is not None:  # filled ahead by stage_regions: a pointer swap (a new object takes it as is)
            if obj.data != staged:
                self.replaced.append(obj.data)
                obj.data = staged
            obj.data.use_extra_user = False
            del obj.data[STAGED_PROP]
            stream.swapped += 1
        else:
            t0 = time.perf_counter()
            merged = merge_pieces(stream.pieces_of(sorted(stream.by_region[region])))
            fill_region_mesh(obj.data, merged)
            filled = (len(merged.triangles), time.perf_counter() - t0)
        _assign_material(obj, self.material)
        return filled

    def finish(self, left: set, written: int) -> None:
        """After the writes: meshes a swap replaced go, and the stream learns what the scene holds."""
        if self.replaced:
            bpy.data.batch_remove([m for m in self.replaced if m.users == 0])
        self.stream.objects = len(self.existing)
        self.stream.writes_waited = not written and bool(left)  # then the next call writes one region


def _take_staged(stream, region):
    """The mesh stage_regions filled for `region` and the plan shown now, if it holds exactly what the
    region shows now."""
    entry = stream.staged.pop((region, id(stream.plan)), None)
    if entry is None:
        return None
    name, meshes, plan = entry
    mesh = bpy.data.meshes.get(name)
    if plan is not stream.plan or mesh is None or not mesh.get(STAGED_PROP):
        return None  # undone, purged or renamed: write the region as usual
    shown = [stream.chunks[k] for k in sorted(stream.by_region.get(region, ()))]
    if len(shown) == len(meshes) and all(a is b for a, b in zip(shown, meshes)):
        return mesh
    remove_staged_meshes([name])
    return None


def _assign_material(obj, mat) -> None:
    if mat is None:
        return  # the artist deleted the surface material: the regions keep what they had
    if not obj.data.materials:
        obj.data.materials.append(mat)
    elif obj.data.materials[0] != mat:
        obj.data.materials[0] = mat
