"""Which faces of each planned chunk meet a coarser neighbour, so they get Transvoxel transition cells,
and where the chunk's neighbours will move the vertices they share with it as it does.

Bit 2 * axis + side of a chunk's mask is set when the chunk's face on that side (side 0: the low face,
-axis; side 1: the high face, +axis) touches a chunk of the plan one level coarser. The planner's 2:1
balance makes "one level coarser" the only case; a finer neighbour handles the face from its side.

A chunk with transition faces moves the vertices near them inward (secondary positions). A vertex on
a face, or on an edge, of the chunk is shared with the chunks beyond it, so it may move only where
they all move it alike: the agreement bits (core/chunks.py) say where. A face agrees when the
same-level neighbour across it has the same transition faces on the four faces perpendicular to it
(the only ones a vertex on the shared face can be near); a chunk edge agrees when all four chunks
around it are in the plan at one level and have the same transition faces across the edge's ends.
Both conditions are about the group of chunks, not the chunk, so every member reads the same bit.
Chunks without transition faces move nothing and get mask 0.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from ..core.chunks import AGREE_EDGE_SHIFT, AGREE_FACE_SHIFT, FACES, ChunkKey, face_axes, face_bit, key_array

__all__ = ["FACES", "face_bit", "transition_masks"]

# Per axis: the transition bits of the faces perpendicular to it, and of the two faces along it.
_ACROSS = {a: sum(face_bit(b, s) for b in range(3) if b != a for s in (0, 1)) for a in range(3)}
_ALONG = {a: face_bit(a, 0) | face_bit(a, 1) for a in range(3)}


class _Lookup:
    """The plan's chunks by code, so a whole array of neighbours is found at once. Coordinates are
    taken from each level's lowest, with a chunk of margin each side, so a neighbour's code is the
    chunk's plus a stride; a plan's levels span a few dozen chunks each, so the codes index a dense
    table (sorted codes and a binary search where they would not)."""

    DENSE_LIMIT = 1 << 22  # entries: 32 MB at most

    def __init__(self, keys: list) -> None:
        self.keys = arr = key_array(keys)
        levels, xyz = arr[:, 0], arr[:, 1:]
        self.lowest = lowest = np.zeros((int(levels.max()) + 1, 3), dtype=np.int64)
        for level in np.unique(levels):
            lowest[level] = xyz[levels == level].min(axis=0) - 1
        rel = xyz - lowest[levels]
        self.size = size = int(rel.max()) + 2
        if (int(levels.max()) + 1) * size**3 >= 2**62:
            raise ValueError("plan too wide to look up")
        self.strides = np.array([size * size, size, 1], dtype=np.int64)
        self.codes = ((levels * size + rel[:, 0]) * size + rel[:, 1]) * size + rel[:, 2]
        total = (int(levels.max()) + 1) * size**3
        if total <= self.DENSE_LIMIT:
            self.table = np.full(total, -1, dtype=np.int64)
            self.table[self.codes] = np.arange(len(keys))
        else:
            self.table = None
            self.order = np.argsort(self.codes)
            self.sorted = self.codes[self.order]

    def find_at(self, levels: np.ndarray, xyz: np.ndarray) -> np.ndarray:
        """Index of the chunk at each (level, xyz) in the plan, or -1: any chunk coordinates, in the
        table's range or not."""
        top = len(self.lowest) - 1
        level = np.minimum(levels, top)
        rel = xyz - self.lowest[level]
        inside = (levels <= top) & ((rel >= 0) & (rel < self.size)).all(axis=1)
        codes = ((level * self.size + rel[:, 0]) * self.size + rel[:, 1]) * self.size + rel[:, 2]
        return np.where(inside, self.find(np.where(inside, codes, 0)), -1)

    def find(self, codes: np.ndarray) -> np.ndarray:
        """Index of each code's chunk in the plan, or -1 (codes of the plan's chunks' neighbours)."""
        if self.table is not None:
            return self.table[codes]
        at = np.minimum(np.searchsorted(self.sorted, codes), len(self.sorted) - 1)
        return np.where(self.sorted[at] == codes, self.order[at], -1)


def _coarser_faces(lookup: _Lookup) -> np.ndarray:
    """Per chunk of the plan, the bits of its faces that touch a chunk one level coarser."""
    levels, xyz = lookup.keys[:, 0], lookup.keys[:, 1:]
    parent = xyz >> 1
    faces = np.zeros(len(xyz), dtype=np.int64)
    for axis, side in FACES:
        # A face meets a coarser chunk only where it is on the parent's boundary: the low face of an
        # even chunk, the high face of an odd one.
        outer = (xyz[:, axis] & 1) == side
        beyond = parent.copy()
        beyond[:, axis] = (xyz[:, axis] + (2 * side - 1)) >> 1
        hit = outer & (lookup.find_at(levels + 1, beyond) >= 0)
        faces |= hit.astype(np.int64) * face_bit(axis, side)
    return faces


def transition_masks(plan: Iterable[ChunkKey]) -> dict[ChunkKey, int]:
    """{key: transition mask} for every key of the plan (0 where no face meets a coarser chunk)."""
    keys = list(plan if isinstance(plan, (set, frozenset)) else frozenset(plan))
    if not keys:
        return {}
    lookup = _Lookup(keys)
    faces = _coarser_faces(lookup)
    masks = faces.copy()
    chunks = np.nonzero(faces)[0]
    if len(chunks):
        own = faces[chunks]
        # Every neighbour the agreement bits ask about: the six across the faces, then per chunk edge
        # the three around it; one search for them all.
        steps = [{a: 2 * side - 1} for a, side in FACES]
        edges = [(e, su, sv) for e in range(3) for su in (0, 1) for sv in (0, 1)]
        for e, su, sv in edges:
            u, v = face_axes(e)
            steps += [{u: 2 * su - 1}, {v: 2 * sv - 1}, {u: 2 * su - 1, v: 2 * sv - 1}]
        shifts = np.array([sum(d * lookup.strides[a] for a, d in step.items()) for step in steps])
        near = lookup.find(lookup.codes[chunks][None, :] + shifts[:, None])  # (steps, chunks)
        found, near_faces = near >= 0, faces[near]
        for n, (a, side) in enumerate(FACES):
            same = found[n] & (near_faces[n] & _ACROSS[a] == own & _ACROSS[a])
            masks[chunks] |= same.astype(np.int64) << (AGREE_FACE_SHIFT + 2 * a + side)
        for n, (e, su, sv) in enumerate(edges):
            rows = slice(6 + 3 * n, 9 + 3 * n)
            group = found[rows] & (near_faces[rows] & _ALONG[e] == own & _ALONG[e])
            masks[chunks] |= group.all(axis=0).astype(np.int64) << (AGREE_EDGE_SHIFT + 4 * e + su + 2 * sv)
    return dict(zip(keys, masks.tolist()))
