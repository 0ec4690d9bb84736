"""What each frame of a moving viewer makes for the plans ahead, and which regions a switch changes:
the look-ahead's work as pure functions of plans, the store and the shown chunks (lookahead.py decides
when). Pure Python (no bpy)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..core.chunks import ChunkKey, key_array
from ..core.regions import REGION_SHIFT, RegionKey, region_of
from ..core.rows import unique_rows
from ..core.settings import PlanetSettings
from ..gpu.mesh import ChunkMesh
from ..lod import nearest_first
from .store import Item, MeshStore

MAX_QUOTA = 40  # chunks one frame makes at most, however close a forecast switch: the switch may not
# come, and one that is not ready waits a few frames instead (hold_decision)

Switch = tuple[int, frozenset[ChunkKey]]  # a forecast switch: (the viewer step that makes it, its plan)


# -- each frame's work ---------------------------------------------------------------------------------

def region_by_region(keys: Sequence[ChunkKey]) -> list[ChunkKey]:
    """The keys grouped by region, regions in the order of their first key, keys in order within each.

    Made in this order, the chunks complete one region after another, and stage_regions fills each
    region as soon as it is complete, a few every frame. Made nearest first across regions, nearly
    every region would wait for its last chunk until the last frames before the switch. In numpy: a
    forecast plan has a thousand keys and more, and live mode forecasts every tick."""
    keys = list(keys)
    if len(keys) < 2:
        return keys
    arr = key_array(keys)
    arr[:, 1:] >>= REGION_SHIFT  # each key's region
    first, inverse = unique_rows(arr)
    place = np.empty(len(first), dtype=np.int64)
    place[np.argsort(first)] = np.arange(len(first))  # regions in the order of their first key
    return [keys[i] for i in np.argsort(place[inverse], kind="stable").tolist()]


def rebuilt(plan: frozenset[ChunkKey], valid, chunks: dict[ChunkKey, ChunkMesh],
            masks: dict[ChunkKey, int]) -> tuple[ChunkKey, ...]:
    """Chunks shown now (valid, with their meshes in `chunks`) that the plan keeps but with other
    transition faces, so its switch rebuilds them; in key order. Empty meshes are not rebuilt."""
    return tuple(sorted(k for k in plan & valid if chunks[k].transitions != masks[k] and len(chunks[k].positions)))


def plan_items(plan: frozenset[ChunkKey], shown: frozenset[ChunkKey], viewer: Sequence[float],
               planet: PlanetSettings, masks: dict[ChunkKey, int], rebuilt_keys: Sequence[ChunkKey]) -> list[Item]:
    """Everything the switch from the shown plan to `plan` makes, as (key, mask): the chunks it adds,
    nearest to the viewer where it switches first, and the chunks it rebuilds (rebuilt_keys), grouped
    region by region (each rebuilt chunk joins its region's group)."""
    keys = nearest_first(plan - shown, viewer, planet)
    return [(k, masks[k]) for k in region_by_region(keys + tuple(rebuilt_keys))]


def work_lists(lists: Sequence[Sequence[Item]], store: MeshStore, flying, valid=frozenset(),
               chunks: dict[ChunkKey, ChunkMesh] | None = None) -> list[list[Item]]:
    """Per forecast plan, what of its list (plan_items) is still to make, in order: neither in the
    store nor in a job in flight (flying), nor in an earlier plan's list. Lists made before the plan
    shown now switched in pass that plan's valid keys and shown meshes (valid, chunks): what is shown
    since with the same faces, or empty, is left out too."""
    seen: set = set()
    empty, stored = store.empty, store.meshes
    orders = []
    for items in lists:
        order = []
        for item in items:
            if item in seen or item[0] in empty or item in stored or item in flying:
                continue
            seen.add(item)
            if item[0] in valid:
                mesh = chunks[item[0]]
                if mesh.transitions == item[1] or not mesh.vertex_count:
                    continue
            if store.recall(item):  # shown before: in the store again, nothing to make
                continue
            order.append(item)
        orders.append(order)
    return orders


def frames_to(index: int) -> int:
    """Frames, this one included, to have a forecast switch ready in: up to the switch (index: the
    viewer step that makes it). The grace a switch may be held for is kept for bursts the forecast did
    not see coming."""
    return max(1, index)


def frame_quota(switches: Sequence[Switch], orders: Sequence[Sequence[Item]]) -> int:
    """How many chunks this frame makes (orders: per forecast plan, what it still needs beyond the
    earlier plans, as work_lists gives it): enough for every plan to be ready by its switch if each
    frame up to it makes as many, so the work spreads evenly; at most MAX_QUOTA."""
    quota = cumulative = 0
    for (index, _), order in zip(switches, orders):
        cumulative += len(order)
        quota = max(quota, -(-cumulative // frames_to(index)))
    return min(quota, MAX_QUOTA)


# -- the regions a switch changes ----------------------------------------------------------------------

def changing_regions(plan: frozenset[ChunkKey], shown: frozenset[ChunkKey], rebuilt_keys, chunks,
                     valid) -> list[RegionKey]:
    """Regions whose content the switch from the shown plan to `plan` may change: those of chunks it
    adds, drops or rebuilds with other transition faces (rebuilt_keys), or of leftovers still shown
    (in `chunks`, not `valid`); in order."""
    keys = (plan - shown) | (shown - plan) | set(rebuilt_keys)
    keys |= set(chunks) - valid
    return sorted({region_of(k) for k in keys})


def regions_between(before: frozenset[ChunkKey], masks_before: dict[ChunkKey, int], plan: frozenset[ChunkKey],
                    masks: dict[ChunkKey, int]) -> list[RegionKey]:
    """Regions whose content may differ between two plans: of chunks only one has, or both with other
    transition faces; in order."""
    keys = set(plan - before) | (before - plan)
    keys.update(k for k in plan & before if masks[k] != masks_before[k])
    return sorted({region_of(k) for k in keys})


def region_meshes(keys: Sequence[ChunkKey], masks: dict[ChunkKey, int], store: MeshStore, chunks, valid,
                  before=None, masks_before=None) -> tuple[list[ChunkMesh] | None, Item | None]:
    """The meshes with triangles a region shows once a plan (with these masks; keys: its keys in the
    region, in key order) is shown, from the shown chunks (chunks, valid) and the store: (meshes, None),
    or (None, the first (key, mask) still to make). With `before` (the next forecast plan, and its masks),
    for the plan after it: a key `before` has shows what `before` will show with that key, where the
    faces agree, and the other keys come from the store."""
    empty, stored = store.empty, store.meshes
    meshes = []
    for key in keys:
        mask, mesh = masks[key], None
        if before is not None and key in before:
            mesh = _next_mesh(key, masks_before[key], store, chunks, valid)
            if mesh is not None and mesh.vertex_count and mesh.transitions != mask:
                mesh = None
        elif before is None and key in valid:
            mesh = chunks[key]
            if mesh.vertex_count and mesh.transitions != mask:
                mesh = None
        if mesh is None:
            mesh = empty.get(key) or stored.get((key, mask))
            if mesh is None:
                return None, (key, mask)
        if mesh.triangle_count:
            meshes.append(mesh)
    return meshes, None


def _next_mesh(key: ChunkKey, mask: int, store: MeshStore, chunks, valid) -> ChunkMesh | None:
    """The mesh a chunk of the next plan will show with `mask`: shown now if alike, else stored."""
    if key in valid:
        mesh = chunks[key]
        if not mesh.vertex_count or mesh.transitions == mask:
            return mesh
    return store.empty.get(key) or store.meshes.get((key, mask))
