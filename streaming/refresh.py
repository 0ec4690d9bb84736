"""Synchronous refresh: plan, generate and write until the planet matches the viewer. The headless
entry point (timers never fire in background mode) and what render handlers call before a frame."""

from __future__ import annotations

import time
from dataclasses import dataclass

from ..core.attributes import surface_height
from ..core.regions import group_by_region, merge_meshes, region_of
from ..gpu.api import shared_worker
from ..lod import diff
from .mesh_writer import fill_mesh
from .planet_state import state_for
from .region_objects import chunk_collection, region_object, region_objects, remove_objects
from .viewer import viewer_position

BATCH_FOR_PROGRESS = 64


@dataclass
class RefreshReport:
    built: int
    dropped: int
    chunks: int
    triangles: int
    objects: int
    seconds: float
    backend: str

    def message(self) -> str:
        return (f"{self.chunks} chunks ({self.built} built, {self.dropped} dropped), "
                f"{self.triangles:,} triangles in {self.objects} objects, {self.seconds:.2f} s on {self.backend}")


def is_planet(obj) -> bool:
    return obj is not None and obj.type == "EMPTY" and obj.planet.is_planet


def refresh_planet(planet_obj, scene, progress=None) -> RefreshReport:
    """Bring one planet's chunks up to date for the scene camera. Raises ValueError on bad settings
    before touching anything."""
    t0 = time.perf_counter()
    planet, lod = planet_obj.planet.to_settings()
    state = state_for(planet_obj.planet.uid)
    if state.settings != planet:
        state.chunks.clear()  # every chunk changes with the settings
    viewer = viewer_position(planet_obj, scene)
    plan = state.planner.update(viewer, planet, lod)
    step = diff(frozenset(state.chunks), plan, viewer, planet)

    worker = shared_worker()
    built = {}
    todo = list(step.to_build)
    for start in range(0, len(todo), BATCH_FOR_PROGRESS):
        for mesh in worker.generate(todo[start : start + BATCH_FOR_PROGRESS], planet):
            built[mesh.key] = mesh
        if progress:
            progress(min(start + BATCH_FOR_PROGRESS, len(todo)) / max(len(todo), 1))

    existing = region_objects(planet_obj.planet.uid)
    touched = {region_of(k).label for k in (*built, *step.to_drop)}
    if state.settings != planet:
        touched |= set(existing)  # old geometry belongs to other settings (or to a previous session)
    for key in step.to_drop:
        state.chunks.pop(key, None)
    state.chunks.update(built)
    state.settings = planet
    state.dirty = False

    regions = group_by_region(k for k, m in state.chunks.items() if m.triangle_count)
    by_label = {r.label: (r, keys) for r, keys in regions.items()}
    collection = chunk_collection(planet_obj)
    stale = [label for label in touched if label in existing and label not in by_label]
    remove_objects([existing.pop(label) for label in stale])
    for label in touched:
        if label not in by_label:
            continue
        region, keys = by_label[label]
        obj = region_object(planet_obj, collection, region, existing)
        origin = region.origin(planet.voxel_size)
        pos, nrm, tri = merge_meshes([state.chunks[k] for k in keys], origin)
        fill_mesh(obj.data, pos, nrm, tri, {"height": surface_height(pos, origin, planet)})
        assign_material(obj)
    triangles = sum(m.triangle_count for m in state.chunks.values())
    return RefreshReport(len(built), len(step.to_drop), len(state.chunks), triangles, len(by_label),
                         time.perf_counter() - t0, worker.backend_name)


def assign_material(obj) -> None:
    from .. import material

    mat = material.planet_material()
    if obj.data.materials:
        obj.data.materials[0] = mat
    else:
        obj.data.materials.append(mat)
