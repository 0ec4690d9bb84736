"""Which leftover chunks may go now, kept up to date as chunks arrive: lod.droppable's answer by the same
rule (an old chunk goes once no chunk still pending overlaps it), without asking it of the whole plan on
every tick. Asking costs a pass over every pending and leftover chunk (14 ms a tick at voxel 64 in live
mode on the benchmark machine); an arrival here costs a few set operations.
"""

from __future__ import annotations

from collections.abc import Iterable

from ..core.chunks import ChunkKey
from ..lod import overlapping


class DropIndex:
    """Leftover -> pending chunks overlapping it, and back, for one (leftovers, pending) state.

    Built from the state once (lazily: a refresh that generates everything at once never needs it), then
    told of each arrival; any other change of the stream's plan or chunks must call invalidate().
    """

    def __init__(self) -> None:
        self.built = False
        self._blockers: dict[ChunkKey, set[ChunkKey]] = {}  # leftover -> pending chunks overlapping it
        self._blocks: dict[ChunkKey, set[ChunkKey]] = {}  # pending chunk -> leftovers it holds back
        self._free: set[ChunkKey] = set()  # leftovers nothing pending overlaps: may go now

    def invalidate(self) -> None:
        self.built = False
        self._blockers, self._blocks, self._free = {}, {}, set()

    def build(self, leftovers: Iterable[ChunkKey], pending: Iterable[ChunkKey]) -> None:
        self.invalidate()
        for old, replacements in overlapping(leftovers, pending).items():
            if not replacements:
                self._free.add(old)
                continue
            self._blockers[old] = set(replacements)
            for new in replacements:
                self._blocks.setdefault(new, set()).add(old)
        self.built = True

    def arrived(self, key: ChunkKey) -> None:
        """`key` is no longer pending (it is in, and shown or empty)."""
        if not self.built:
            return
        self._blockers.pop(key, None)  # a rebuilt chunk was its own leftover: now it is valid
        self._free.discard(key)
        for old in self._blocks.pop(key, ()):
            rest = self._blockers.get(old)
            if rest is None:
                continue
            rest.discard(key)
            if not rest:
                del self._blockers[old]
                self._free.add(old)

    def take_free(self) -> set[ChunkKey]:
        """The leftovers that may go now (each returned once)."""
        free, self._free = self._free, set()
        return free
