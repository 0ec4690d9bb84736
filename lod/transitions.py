"""Which faces of each planned chunk meet a coarser neighbour, so they get Transvoxel transition cells.

Bit 2 * axis + side of a chunk's mask is set when the chunk's face on that side (side 0: the low face,
-axis; side 1: the high face, +axis) touches a chunk of the plan one level coarser. The planner's 2:1
balance makes "one level coarser" the only case; a finer neighbour handles the face from its side.
"""

from __future__ import annotations

from collections.abc import Iterable

from ..core.chunks import FACES, ChunkKey, face_bit

__all__ = ["FACES", "face_bit", "transition_masks"]


def transition_masks(plan: Iterable[ChunkKey]) -> dict[ChunkKey, int]:
    """{key: 6-bit transition mask} for every key of the plan (0 where no face meets a coarser chunk)."""
    plan = plan if isinstance(plan, (set, frozenset)) else frozenset(plan)
    masks = {}
    for key in plan:
        up, x, y, z = key.level + 1, key.x, key.y, key.z
        px, py, pz = x >> 1, y >> 1, z >> 1
        # A face meets a coarser chunk only where it is on the parent's boundary (ChunkKey == tuple).
        masks[key] = (
            ((not x & 1) and (up, (x - 1) >> 1, py, pz) in plan)
            | ((x & 1) and (up, (x + 1) >> 1, py, pz) in plan) << 1
            | ((not y & 1) and (up, px, (y - 1) >> 1, pz) in plan) << 2
            | ((y & 1) and (up, px, (y + 1) >> 1, pz) in plan) << 3
            | ((not z & 1) and (up, px, py, (z - 1) >> 1) in plan) << 4
            | ((z & 1) and (up, px, py, (z + 1) >> 1) in plan) << 5
        )
    return masks
