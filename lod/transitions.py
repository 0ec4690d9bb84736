"""Which faces of each planned chunk meet a coarser neighbour, so they get Transvoxel transition cells.

Bit 2 * axis + side of a chunk's mask is set when the chunk's face on that side (side 0: the low face,
-axis; side 1: the high face, +axis) touches a chunk of the plan one level coarser. The planner's 2:1
balance makes "one level coarser" the only case; a finer neighbour handles the face from its side.
"""

from __future__ import annotations

from collections.abc import Iterable

from ..core.chunks import ChunkKey

FACES = tuple((axis, side) for axis in range(3) for side in (0, 1))


def face_bit(axis: int, side: int) -> int:
    return 1 << (2 * axis + side)


def transition_masks(plan: Iterable[ChunkKey]) -> dict[ChunkKey, int]:
    """{key: 6-bit transition mask} for every key of the plan (0 where no face meets a coarser chunk)."""
    plan = frozenset(plan)
    masks = {}
    for key in plan:
        mask = 0
        cell = (key.x, key.y, key.z)
        for axis, side in FACES:
            n = list(cell)
            n[axis] += 1 if side else -1
            coarser = ChunkKey(key.level + 1, n[0] >> 1, n[1] >> 1, n[2] >> 1)
            if coarser in plan:
                mask |= face_bit(axis, side)
        masks[key] = mask
    return masks
