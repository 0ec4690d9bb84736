"""From one plan to the next without holes: what to build (nearest first), what to drop, and when.

Chunks are aligned octree cells, so two chunks overlap exactly when one is an ancestor of (or equal to)
the other. That turns every overlap question into a few dict lookups per level instead of a geometric
search.
"""

from __future__ import annotations

from collections.abc import Collection, Iterable, Iterator, Sequence
from typing import NamedTuple

import numpy as np

from ..core.chunks import CHUNK_CELLS, ChunkKey, key_array
from ..core.settings import PlanetSettings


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


def overlap_pairs(old: Collection[ChunkKey], new: Collection[ChunkKey]) -> Iterator[tuple[ChunkKey, ChunkKey]]:
    """Every (old chunk, new chunk) pair that overlaps, each once; old and new are sets (or dicts) of
    keys."""
    old_levels = _levels(old)
    new_levels = _levels(new)
    for n in new:  # old chunks that contain n (or equal it)
        level, x, y, z = n
        for lv in old_levels:
            if lv >= level:
                d = lv - level
                a = (lv, x >> d, y >> d, z >> d)
                if a in old:
                    yield a, n
    for o in old:  # new chunks that strictly contain o
        level, x, y, z = o
        for lv in new_levels:
            if lv > level:
                d = lv - level
                a = (lv, x >> d, y >> d, z >> d)
                if a in new:
                    yield o, a


_PACK_BITS = 21  # per coordinate in overlap_index_pairs' codes: |x| < 2**20 chunks (Earth at 1 m: 400,000)


def _pack(xyz: np.ndarray) -> np.ndarray:
    bias, size = 1 << (_PACK_BITS - 1), 1 << _PACK_BITS
    return ((xyz[:, 0] + bias) * size + (xyz[:, 1] + bias)) * size + (xyz[:, 2] + bias)


def overlap_index_pairs(old: np.ndarray, new: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """overlap_pairs for key arrays (core.chunks.key_array), vectorised: (indices into old, indices into
    new) of every overlapping pair, each once; None where coordinates are too large to pack."""
    empty = np.zeros(0, dtype=np.int64)
    if not len(old) or not len(new):
        return empty, empty
    if max(np.abs(old[:, 1:]).max(), np.abs(new[:, 1:]).max()) >= 1 << (_PACK_BITS - 1):
        return None
    rows_old = {lv: np.nonzero(old[:, 0] == lv)[0] for lv in np.unique(old[:, 0]).tolist()}
    rows_new = {lv: np.nonzero(new[:, 0] == lv)[0] for lv in np.unique(new[:, 0]).tolist()}
    found_old, found_new = [empty], [empty]
    for lo, io in rows_old.items():
        for ln, jn in rows_new.items():
            # The finer side's ancestors at the coarser side's level, looked up among the coarser's keys
            # (equal levels on the first branch: an old chunk equal to a new one pairs once).
            fine, coarse, d = (new[jn, 1:], old[io, 1:], lo - ln) if lo >= ln else (old[io, 1:], new[jn, 1:], ln - lo)
            codes = _pack(coarse)
            order = np.argsort(codes)
            wanted = _pack(fine >> d)
            at = np.minimum(np.searchsorted(codes[order], wanted), len(codes) - 1)
            hit = np.nonzero(codes[order][at] == wanted)[0]
            match = order[at[hit]]
            if lo >= ln:
                found_old.append(io[match])
                found_new.append(jn[hit])
            else:
                found_old.append(io[hit])
                found_new.append(jn[match])
    return np.concatenate(found_old), np.concatenate(found_new)


def overlapping(old: Iterable[ChunkKey], new: Iterable[ChunkKey]) -> dict[ChunkKey, frozenset[ChunkKey]]:
    """Map each old chunk to the chunks of `new` whose region overlaps it (its replacements).

    Passing the diff's to_build as `new` is enough when every other chunk of the next plan is already
    built; passing the whole next plan is also exact, just slower.
    """
    found: dict[ChunkKey, set] = {k: set() for k in frozenset(old)}
    for o, n in overlap_pairs(found, frozenset(new)):
        found[o].add(n)
    return {k: frozenset(v) for k, v in found.items()}


def replacements(dropped: ChunkKey, next_plan: Iterable[ChunkKey]) -> frozenset[ChunkKey]:
    """The chunks of next_plan that overlap `dropped`: what must be ready before it may disappear."""
    return overlapping((dropped,), next_plan)[dropped]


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
