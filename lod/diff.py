"""From one plan to the next without holes: what to build (nearest first), what to drop, and when.

Chunks are aligned octree cells, so two chunks overlap exactly when one is an ancestor of (or equal to)
the other. That turns every overlap question into a few dict lookups per level instead of a geometric
search.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import NamedTuple

import numpy as np

from ..core.chunks import ChunkKey, key_array
from ..core.settings import CHUNK_CELLS, PlanetSettings


class Diff(NamedTuple):
    to_build: tuple[ChunkKey, ...]  # next - previous, nearest to the viewer first
    to_drop: frozenset[ChunkKey]  # previous - next; remove each only once droppable() says so


def nearest_first(keys: Iterable[ChunkKey], viewer: Sequence[float], planet: PlanetSettings) -> tuple[ChunkKey, ...]:
    """Keys sorted by distance from the viewer to their closed AABB, ties broken by the key itself.

    The order is a pure function of the key set and viewer, whatever order `keys` came in.
    """
    keys = list(keys)
    if len(keys) < 2:
        return tuple(keys)
    arr = key_array(keys)
    size = (np.int64(CHUNK_CELLS) << arr[:, 0]).astype(np.float64)
    lo = arr[:, 1:].astype(np.float64) * size[:, None]
    u = np.array([float(v) for v in viewer], dtype=np.float64) / planet.voxel_size
    gap = np.maximum(np.maximum(lo - u, u - (lo + size[:, None])), 0.0)
    dist2 = np.einsum("ij,ij->i", gap, gap)
    order = np.lexsort((arr[:, 3], arr[:, 2], arr[:, 1], arr[:, 0], dist2))
    return tuple(keys[i] for i in order.tolist())


def diff(
    previous: frozenset[ChunkKey],
    next_plan: frozenset[ChunkKey],
    viewer: Sequence[float],
    planet: PlanetSettings,
) -> Diff:
    """(to_build, to_drop) taking `previous` to `next_plan`: (previous - to_drop) | to_build == next_plan.

    planet gives the voxel size, which scales the viewer into lattice units for the distance sort.
    """
    previous = frozenset(previous)
    next_plan = frozenset(next_plan)
    return Diff(nearest_first(next_plan - previous, viewer, planet), previous - next_plan)


def _levels(keys: Iterable[tuple]) -> list[int]:
    return sorted({k[0] for k in keys})


def overlapping(old: Iterable[ChunkKey], new: Iterable[ChunkKey]) -> dict[ChunkKey, frozenset[ChunkKey]]:
    """Map each old chunk to the chunks of `new` whose region overlaps it (its replacements).

    Passing the diff's to_build as `new` is enough when every other chunk of the next plan is already
    built; passing the whole next plan is also exact, just slower.
    """
    old_set = frozenset(old)
    new_set = frozenset(new)
    found: dict[tuple, set] = {k: set() for k in old_set}
    old_levels = _levels(old_set)
    new_levels = _levels(new_set)
    for n in new_set:  # old chunks that contain n (or equal it)
        level, x, y, z = n
        for lv in old_levels:
            if lv >= level:
                d = lv - level
                a = (lv, x >> d, y >> d, z >> d)
                if a in found:
                    found[a].add(n)
    for o in old_set:  # new chunks that strictly contain o
        level, x, y, z = o
        for lv in new_levels:
            if lv > level:
                d = lv - level
                a = (lv, x >> d, y >> d, z >> d)
                if a in new_set:
                    found[o].add(ChunkKey(*a))
    return {ChunkKey(*k): frozenset(v) for k, v in found.items()}


def replacements(dropped: ChunkKey, next_plan: Iterable[ChunkKey]) -> frozenset[ChunkKey]:
    """The chunks of next_plan that overlap `dropped`: what must be ready before it may disappear."""
    return overlapping((dropped,), next_plan)[ChunkKey(*dropped)]


def droppable(
    to_drop: Iterable[ChunkKey], ready: Iterable[ChunkKey], next_plan: Iterable[ChunkKey]
) -> frozenset[ChunkKey]:
    """The chunks of to_drop that can be removed now without opening a hole.

    An old chunk may go once every chunk of next_plan overlapping it is in `ready` (built, including
    chunks whose meshing found no surface). Old chunks that nothing replaces (culled, or outside the
    new coarsest cube) may go at once. Works for any set of displayed-but-stale chunks, even ones left
    over from several plans ago, since it only looks at the next plan.
    """
    drop = frozenset(to_drop)
    ready = ready if isinstance(ready, (set, frozenset)) else frozenset(ready)
    pending = frozenset(next_plan).difference(ready)
    if not drop or not pending:
        return drop
    blocked = {o for o, repl in overlapping(drop, pending).items() if repl}
    return drop - blocked
