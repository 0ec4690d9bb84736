"""Chunk sets for baking: every chunk of one level in the surface band, and the union of several LOD
plans (a camera path) made into one tiling without overlaps or gaps."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from ..core.chunks import ChunkKey, chunk_size
from ..core.settings import PlanetSettings
from ..lod.band import Box, band_chunks, planet_range
from ..lod.cubes import inner_lattice_radius, outer_lattice_radius
from ..lod.edit_chunks import extra_chunks, in_box, protruding, reach, with_edit_chunks


def uniform_chunks(planet: PlanetSettings, level: int) -> list[ChunkKey]:
    """Every chunk of `level` that can hold surface: the whole planet at one voxel size."""
    r_out, r_in = outer_lattice_radius(planet), inner_lattice_radius(planet)
    lo, hi = planet_range(level, reach(planet.edits, planet.voxel_size, r_in, r_out))
    box = Box(level, (lo,) * 3, (hi + 1,) * 3)
    levels, xyz = band_chunks([box], r_in, r_out)
    if len(planet.edits):
        extra = in_box(extra_chunks(planet.edits, planet.voxel_size, level, r_in, r_out), box.lo, box.hi)
        levels, xyz = with_edit_chunks(levels, xyz, [(level, extra)])
    return [(level, *map(int, c)) for c in xyz]


def _in_band(key: ChunkKey, r_in: float, r_out: float, edit_boxes=None) -> bool:
    """Whether the chunk meets the band, or the box of an edit that reaches outside it."""
    size = chunk_size(key)
    lo = [c * size for c in key[1:]]
    near = sum(max(a, -(a + size), 0) ** 2 for a in lo) ** 0.5
    far = sum(max(abs(a), abs(a + size)) ** 2 for a in lo) ** 0.5
    if near <= r_out and far >= r_in:
        return True
    if edit_boxes is None or not len(edit_boxes[0]):
        return False
    a, b = np.array(lo, dtype=np.float64), np.array(lo, dtype=np.float64) + size
    return bool(((a <= edit_boxes[1]) & (b >= edit_boxes[0])).all(axis=1).any())


def refine_union(plans: Iterable[Iterable[ChunkKey]], planet: PlanetSettings) -> frozenset[ChunkKey]:
    """One tiling as fine everywhere as the finest plan that covered it: a chunk that contains finer
    chunks of the union is replaced by its children (band-culled), repeatedly. No overlaps, no gaps."""
    r_out, r_in = outer_lattice_radius(planet), inner_lattice_radius(planet)
    edit_boxes = protruding(planet.edits, planet.voxel_size, r_in, r_out)
    keys = set()
    for plan in plans:
        keys |= set(plan)
    ancestors = set()
    for level, x, y, z in keys:
        for up in range(1, 32 - level):
            ancestors.add((level + up, x >> up, y >> up, z >> up))
    todo = [k for k in keys if k in ancestors]
    while todo:
        key = todo.pop()
        if key not in keys:
            continue
        keys.discard(key)
        level, x, y, z = key
        for dx in (0, 1):
            for dy in (0, 1):
                for dz in (0, 1):
                    child = (level - 1, 2 * x + dx, 2 * y + dy, 2 * z + dz)
                    if child in keys or not _in_band(child, r_in, r_out, edit_boxes):
                        continue
                    keys.add(child)
                    if child in ancestors:
                        todo.append(child)
    return frozenset(keys)
