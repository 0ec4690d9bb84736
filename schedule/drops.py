"""Which leftover chunks may go now, kept up to date as chunks arrive: lod.droppable's answer by the same
rule (an old chunk goes once no chunk still pending overlaps it), without asking it of the whole plan on
every tick. Asking costs a pass over every pending and leftover chunk, a large share of a live tick
at small voxel sizes (docs/performance.md); an arrival here costs a few array and dict operations.
"""

from __future__ import annotations

import time
from collections.abc import Iterable

import numpy as np

from ..core.chunks import ChunkKey, key_array
from ..lod import overlap_index_pairs, overlap_pairs
from .cost_fit import CostFit

# A timed caller (a live tick) builds the index only where its estimated cost ends before the
# deadline, and at the latest on this many calls after the plan began: the leftovers stay shown a few
# ticks longer meanwhile, which opens no hole, and a switch is shown complete only once they go.
MAX_BUILD_WAITS = 4


class BuildCost(CostFit):
    """Seconds a DropIndex build takes, from its leftover and pending chunks (a CostFit)."""

    def __init__(self, seconds_per_chunk: float = 4e-6, fixed_s: float = 5e-4) -> None:
        super().__init__(seconds_per_chunk, fixed_s, min_units=200)

    @property
    def per_chunk(self) -> float:
        return self.per_unit


build_cost = BuildCost()


class DropIndex:
    """Per leftover, how many pending chunks overlap it, and per pending chunk the leftovers it holds
    back, for one (leftovers, pending) state.

    Built from the state once (lazily: a refresh that generates everything at once never needs it), then
    told of each arrival; any other change of the stream's plan or chunks must call invalidate().
    """

    def __init__(self) -> None:
        self.invalidate()

    def invalidate(self) -> None:
        self.built = False
        self.waits = 0  # the calls of timed callers that put the build off (PlanetStream.drop_ready)
        self._old: list[ChunkKey] = []  # the leftovers
        self._old_index: dict[ChunkKey, int] = {}
        self._waiting = np.zeros(0, dtype=np.int64)  # per leftover: pending chunks overlapping it
        self._gone = np.zeros(0, dtype=bool)  # per leftover: freed, or arrived itself (a rebuilt chunk)
        self._new_index: dict[ChunkKey, int] = {}  # pending chunk -> its row of the two arrays below
        self._starts = np.zeros(1, dtype=np.int64)  # pending row j holds back _held[_starts[j]:_starts[j + 1]]
        self._held = np.zeros(0, dtype=np.int64)
        self._free: set[ChunkKey] = set()  # leftovers nothing pending overlaps: may go now

    def fits(self, chunks: int, deadline: float | None) -> bool:
        """Whether a timed caller builds now: never on its first call after the plan began (that one
        has spent much of its time on the plan), then once the estimate of building for `chunks`
        leftover and pending chunks ends before `deadline`, or at the latest on the MAX_BUILD_WAITS-th
        call. Counts the calls it puts off."""
        if deadline is None:
            return True
        waited = self.waits
        if waited >= MAX_BUILD_WAITS or (waited and time.perf_counter() + build_cost.estimate(chunks) <= deadline):
            return True
        self.waits += 1
        return False

    def build(self, leftovers: Iterable[ChunkKey], pending: Iterable[ChunkKey]) -> None:
        t0 = time.perf_counter()
        self.invalidate()
        old, new = list(leftovers), list(pending)
        pairs = overlap_index_pairs(key_array(old), key_array(new))
        if pairs is None:  # coordinates beyond the packed range: the same pairs, one at a time
            old_at, new_at = {k: i for i, k in enumerate(old)}, {k: j for j, k in enumerate(new)}
            found = [(old_at[o], new_at[n]) for o, n in overlap_pairs(old_at, new_at)]
            pairs = tuple(np.array([p[c] for p in found], dtype=np.int64) for c in (0, 1))
        i, j = pairs
        order = np.argsort(j, kind="stable")
        self._held = i[order]
        self._starts = np.searchsorted(j[order], np.arange(len(new) + 1))
        self._waiting = np.bincount(i, minlength=len(old))
        self._gone = self._waiting == 0
        self._old, self._old_index = old, {k: n for n, k in enumerate(old)}
        self._new_index = {k: n for n, k in enumerate(new)}
        self._free = {old[n] for n in np.nonzero(self._gone)[0].tolist()}
        self.built = True
        build_cost.observe(len(old) + len(new), time.perf_counter() - t0)

    def arrived(self, key: ChunkKey) -> None:
        """`key` is no longer pending (it is in, and shown or empty)."""
        if not self.built:
            return
        own = self._old_index.get(key)
        if own is not None:  # a rebuilt chunk was its own leftover: now it is valid
            self._gone[own] = True
            self._free.discard(key)
        row = self._new_index.pop(key, None)
        if row is None:
            return
        held = self._held[self._starts[row] : self._starts[row + 1]]
        if not len(held):
            return
        self._waiting[held] -= 1
        freed = held[(self._waiting[held] == 0) & ~self._gone[held]]
        self._gone[freed] = True
        self._free.update(self._old[n] for n in freed.tolist())

    def take_free(self) -> set[ChunkKey]:
        """The leftovers that may go now (each returned once, unless given back)."""
        free, self._free = self._free, set()
        return free

    def give_back(self, keys: Iterable[ChunkKey]) -> None:
        """Leftovers take_free returned that were not removed: the next take_free returns them again."""
        self._free.update(keys)
