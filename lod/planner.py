"""The ring LOD plan: which chunks, at which level, should exist for a viewer position.

Level 0 is a (2*rings)^3 cube of level-0 chunks around the viewer; each coarser level is the shell
between its own cube (half-width max(rings, 3): narrower cannot stay 2:1 balanced once snapped) and the
finer one (see cubes.py for the snapping). Chunks whose closed AABB misses
the shell between inner_radius and outer_radius are dropped, since they cannot hold surface, unless a
sculpt edit reaches them (edit_chunks.py).

Guarantees (proved by tests/test_lod.py):
  * no two chunks overlap, and together they cover every point of the surface band inside the
    coarsest cube, which contains the whole outer sphere unless lod.max_levels capped the levels;
  * chunks sharing a face differ by at most one level (2:1 balance), because each cube sits inside
    the next with at least one coarser chunk of margin on every side;
  * keys are exact Python ints at any planet size; floats only decide the (conservative) band test.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np

from ..core.chunks import ChunkKey
from ..core.settings import LodSettings, PlanetSettings
from .band import Box, band_chunks, planet_range
from .cubes import inner_lattice_radius, level_cubes, outer_lattice_radius, snap_centre
from .edit_chunks import extra_chunks, in_box, reach, with_edit_chunks
from .frustum import as_planes, inside_mask

Plane = Sequence[float]


Chunks = tuple[np.ndarray, np.ndarray]  # levels (n,) and chunk coordinates xyz (n, 3), int64


def chunk_arrays(centre: Sequence[int], planet: PlanetSettings, lod: LodSettings) -> Chunks:
    """The plan for a level-0 cube centre as arrays (no frustum culling), grouped by level."""
    r_out, r_in = outer_lattice_radius(planet), inner_lattice_radius(planet)
    r_range = reach(planet.edits, planet.voxel_size, r_in, r_out)  # edits may raise land above r_out
    boxes = []
    child = None
    for cube in level_cubes(centre, planet, lod):
        pmin, pmax = planet_range(cube.level, r_range)
        # Clip to the planet's bounding box in Python ints first: far viewers have huge coordinates.
        lo = tuple(max(c, pmin) for c in cube.lo)
        hi = tuple(min(c, pmax + 1) for c in cube.hi)
        if child is None:
            boxes.append(Box(cube.level, lo, hi))
        else:
            hole_lo, hole_hi = child.in_parent()
            boxes.append(Box(cube.level, lo, hi, hole_lo, hole_hi))
        child = cube
    levels, xyz = band_chunks(boxes, r_in, r_out)
    if not len(planet.edits):
        return levels, xyz
    extras = [(b.level, in_box(extra_chunks(planet.edits, planet.voxel_size, b.level, r_in, r_out), *b[1:]))
              for b in boxes]
    return with_edit_chunks(levels, xyz, extras)


def keys_from_arrays(chunks: Chunks, known: dict | None = None) -> frozenset[ChunkKey]:
    """Build the frozenset of ChunkKeys with Python-int fields (tolist converts int64 exactly).

    known: {key: key} of an earlier plan, whose key objects are reused: a move changes a few percent of
    a plan, and reused keys are objects the allocator and the cycle collector's young passes never see.
    """
    levels, xyz = chunks
    rows = zip(levels.tolist(), *xyz.T.tolist())
    if not known:
        return frozenset(rows)
    get = known.get
    return frozenset([get(row) or row for row in rows])


def cull_frustum(chunks: Chunks, frustum: Iterable[Plane], voxel_size: float) -> Chunks:
    """Drop chunks whose AABB is fully outside some frustum plane (see frustum.py)."""
    levels, xyz = chunks
    keep = inside_mask(levels, xyz, as_planes(frustum), voxel_size)
    return levels[keep], xyz[keep]


def plan_at(
    centre: Sequence[int],
    planet: PlanetSettings,
    lod: LodSettings,
    frustum: Iterable[Plane] | None = None,
) -> frozenset[ChunkKey]:
    """The plan for a level-0 cube centre (as returned by cubes.snap_centre); see plan()."""
    chunks = chunk_arrays(centre, planet, lod)
    if lod.frustum_culling and frustum is not None:
        chunks = cull_frustum(chunks, frustum, planet.voxel_size)
    return keys_from_arrays(chunks)


def plan(
    viewer: Sequence[float],
    planet: PlanetSettings,
    lod: LodSettings,
    frustum: Iterable[Plane] | None = None,
) -> frozenset[ChunkKey]:
    """Chunks to show for a viewer at planet-space position `viewer` (Blender units). Pure.

    The plan depends on the viewer only through snap_centre(viewer), so it is piecewise constant: it
    changes only when the viewer crosses a snapping border, half a snap_step from a cube centre (every
    other level-0 chunk boundary, or every fourth from WIDE_SNAP_RINGS rings). Use Planner for
    hysteresis on top of that.

    frustum: optional (a, b, c, d) planes in planet space, inside where a*x + b*y + c*z + d >= 0. It is
    applied only when lod.frustum_culling is true; a chunk is kept unless its AABB is fully outside a
    plane.
    """
    return plan_at(snap_centre(viewer, planet, lod.rings), planet, lod, frustum)
