"""Write a planet's shown chunks into its region objects (main thread only)."""

from __future__ import annotations

import time

import bpy

from ..core.ownership import STAGED_PROP, UID_PROP
from ..core.regions import merge_pieces, region_label, region_pieces
from ..schedule.cost_fit import CostFit
from ..schedule.lookahead import MAX_STAGED
from .mesh_writer import fill_region_mesh
from .region_objects import (
    chunk_collection,
    region_object,
    region_objects,
    remove_objects,
    remove_staged_meshes,
)


def write_regions(planet_obj, stream, touched: set, deadline: float | None = None) -> set:
    """Rewrite the touched regions (all of them after a reset); returns the ones left for later: those
    a write would have ended after the deadline (a perf_counter time)."""
    if not touched and not stream.rewrite_all:
        return set()
    if stream.objects is None:
        # A stream's first write (a new, loaded or duplicated planet): its shells may be missing. Later,
        # the properties' update callbacks keep the look in step where it changes.
        from ..material.look import update_look

        update_look(planet_obj)
    existing = region_objects(planet_obj)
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
    collection = chunk_collection(planet_obj)
    left = set()
    written = 0
    order = sorted(r for r in regions if r in wanted)
    staged = {r: m for r in order if (m := _take_staged(stream, r)) is not None}
    if deadline is None:  # all of them now: derive the new chunks' pieces in one pass
        stream.pieces_of([k for r in order if r not in staged for k in wanted[r]])
    replaced = []
    material = _surface_material(planet_obj)  # one lookup for all the regions
    for region in order:
        if deadline is not None and region not in staged and _wait_for_next_call(stream, wanted[region], written,
                                                                           deadline):
            left.add(region)
            continue
        written += 1
        obj = region_object(planet_obj, collection, region, existing, stream.settings.voxel_size, staged.get(region))
        if region in staged:  # filled ahead by stage_regions: a pointer swap (a new object takes it as is)
            if obj.data != staged[region]:
                replaced.append(obj.data)
                obj.data = staged[region]
            obj.data.use_extra_user = False
            del obj.data[STAGED_PROP]
            stream.swapped += 1
        else:
            t0 = time.perf_counter()
            merged = merge_pieces(stream.pieces_of(sorted(wanted[region])))
            fill_region_mesh(obj.data, merged)
            write_cost.observe(len(merged.triangles), time.perf_counter() - t0)
        _assign_material(obj, material)
    if replaced:
        bpy.data.batch_remove([m for m in replaced if m.users == 0])
    stream.objects = len(existing)
    stream.writes_waited = not written and bool(left)  # then the next call writes one region
    return left


class WriteCost(CostFit):
    """Main-thread seconds a region write takes, from its triangles (a CostFit), so a tick starts a
    write only when it should end before the tick's deadline."""

    def __init__(self, seconds_per_triangle: float = 4e-7, fixed_s: float = 3e-4) -> None:
        super().__init__(seconds_per_triangle, fixed_s, min_units=1000)

    @property
    def per_triangle(self) -> float:
        return self.per_unit


write_cost = WriteCost()
# A call's first write may end this long after the deadline: a tick spent mostly on a new plan still
# shows a region (and ends soon after its budget), while one that would end later waits a tick.
FIRST_WRITE_GRACE_S = 0.004


def _wait_for_next_call(stream, keys, written: int, deadline: float) -> bool:
    """Whether a region write waits for a later call: the first of a call goes where its estimated cost
    ends it within FIRST_WRITE_GRACE_S of the deadline (else the next call's first goes whatever the
    time, so no region waits longer), a further one only where it ends before the deadline."""
    if not written and stream.writes_waited:
        return False
    end = time.perf_counter() + write_cost.estimate(sum(stream.chunks[k].triangle_count for k in keys))
    return end > deadline + (0.0 if written else FIRST_WRITE_GRACE_S)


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


def stage_regions(planet_obj, stream, deadline: float | None = None, whole_writes: bool = False) -> int:
    """Fill, ahead of the switches, the meshes of the regions the next two forecast plans change, so a
    switch frame swaps them in instead of writing them (the write was most of its cost once the
    look-ahead had made its chunks). A region is filled for a plan once all its chunks are at hand;
    this frame fills its share of what is left (spread evenly up to each switch, the next plan's
    first), and none once `deadline` (a perf_counter time) has passed (whole_writes: none that would
    end after it, by write_cost's estimate: a live tick keeps its budget). Drops staged meshes the
    forecast no longer wants. Returns how many it filled."""
    ahead = stream.lookahead
    # The plan after next from the third frame after a switch on: the two before have work enough.
    plans = [plan for _, plan in ahead.switches[: 2 if ahead.since_switch > 2 else 1]]
    if not plans:  # no forecast (the camera stopped or jumped): nothing staged will be swapped in
        remove_staged_meshes([name for name, *_ in stream.staged.values()])
        stream.staged.clear()
        stream.staged_for = ()
        return 0
    checked = (*plans, stream.plan, stream.changes)
    unchanged = len(checked) == len(stream.staged_for) and all(
        a is b for a, b in zip(checked[:-1], stream.staged_for[:-1])) and checked[-1] == stream.staged_for[-1]
    todo, quota, need, wanted = [], 0, 0, {}
    for n, plan in enumerate(plans):
        mine = {region for region, pid in stream.staged if pid == id(plan)}
        ready, waiting = ahead.next_regions(stream, n, skip=mine if unchanged else ())
        if not unchanged:
            wanted.update(((region, id(plan)), meshes) for region, meshes in ready.items())
        new = [(r, plan, m) for r, m in sorted(ready.items()) if (r, id(plan)) not in stream.staged]
        todo += new
        need += len(new) + waiting  # regions to fill by this plan's switch
        quota = min(MAX_STAGED, max(quota, -(-need // ahead.frames_to(ahead.switches[n][0]))))
        if n == 0:
            ahead.unstaged = need
    if not unchanged:  # a plan or the shown chunks moved: keep only what still comes true
        stale = [key for key, (name, meshes, plan) in stream.staged.items() if wanted.get(key) != meshes]
        remove_staged_meshes([stream.staged.pop(key)[0] for key in stale])
        stream.staged_for = checked
    if not todo:
        return 0
    _pieces(stream, [m for _, _, meshes in todo[:quota] for m in meshes])  # this frame's share in one pass
    material = _surface_material(planet_obj)
    filled = 0
    for region, plan, meshes in todo[:quota]:
        if deadline is not None and time.perf_counter() + (
                write_cost.estimate(sum(m.triangle_count for m in meshes)) if whole_writes else 0.0) > deadline:
            break  # the frame is full: the rest is next frame's (a switch not ready waits, see hold)
        mesh = bpy.data.meshes.new(f"{planet_obj.name}.{region_label(region)}")
        mesh[UID_PROP] = stream.uid
        mesh[STAGED_PROP] = True
        mesh.use_extra_user = True  # owned by the stream until swapped in; save_pre drops it
        fill_region_mesh(mesh, merge_pieces(_pieces(stream, meshes)))
        mesh.materials.append(material)  # so the switch frame has nothing left to set
        stream.staged[(region, id(plan))] = (mesh.name, meshes, plan)
        filled += 1
        ahead.unstaged -= plan is plans[0]
    return filled


def _pieces(stream, meshes) -> list:
    """Region pieces for meshes shown now (the stream's) or still in the look-ahead store."""
    shown = [m.key for m in meshes if stream.chunks.get(m.key) is m]
    have = dict(zip(shown, stream.pieces_of(shown)))
    staged = stream.store.pieces
    new = [m for m in meshes if m.key not in have and (m.key not in staged or staged[m.key].source is not m)]
    made = dict(zip((m.key for m in new), region_pieces(new, stream.settings)))
    out = [have.get(m.key) or made.get(m.key) or staged[m.key] for m in meshes]
    stream.store.keep_pieces(made.values())  # bounded as the store is
    return out


def _surface_material(planet_obj):
    from ..material import surface as material

    return material.surface_material(planet_obj)


def _assign_material(obj, mat) -> None:
    if not obj.data.materials:
        obj.data.materials.append(mat)
    elif obj.data.materials[0] != mat:
        obj.data.materials[0] = mat
