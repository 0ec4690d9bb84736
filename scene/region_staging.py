"""Region meshes filled ahead of a look-ahead switch (frame loop and live mode), so the switch frame
swaps them in (scene_writer.RegionWrite) instead of writing them. Main thread only."""

from __future__ import annotations

import time

import bpy

from ..core.ownership import STAGED_PROP, UID_PROP
from ..core.regions import merge_pieces, region_label, region_pieces
from ..schedule.lookahead import MAX_STAGED
from .mesh_writer import fill_region_mesh
from .region_objects import remove_staged_meshes
from .write_budget import write_cost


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
    material = planet_obj.planet.surface_material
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
        if material is not None:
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
