"""Where each LOD level sits: one integer cube per level, snapped so the levels nest into a 2:1 tiling.

Everything here is exact integer arithmetic on chunk coordinates (Python ints), so it holds for any
planet size; floats only enter when the viewer's position is snapped to the level-0 grid.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

from ..core.chunks import CHUNK_CELLS
from ..core.regions import REGION_SPAN
from ..core.settings import LodSettings, PlanetSettings

# Coarser levels need a half-width of at least 3 chunks: the child cube (half-width h/2 in parent chunks)
# sits up to one chunk off-centre after snapping (two with the wide step, see snap_step), and must keep a
# one-chunk margin on every side so a level never touches the level two steps coarser. Half-width 2 only
# works for perfectly concentric cubes.
MIN_COARSE_HALF_WIDTH = 3
# Relative margin on the radii: culling and coverage decisions err towards keeping chunks.
RADIUS_MARGIN = 1e-9
# From this many rings on, every cube moves REGION_SPAN chunks at a time instead of 2 (see snap_step).
WIDE_SNAP_RINGS = 6
# No level is coarser than a voxel of the radius over this: a far viewer sees the whole planet at that
# level (its cube grown to hold the planet), not at the next ones up, so a fall from orbit does not
# switch the whole disc from one coarse level to the next, each twice as rough, frame after frame.
WHOLE_PLANET_VOXELS = 16


class LevelCube(NamedTuple):
    """The cube of chunks covered by levels 0..level, in that level's chunk coordinates.

    Covers chunks lo[i] <= c < lo[i] + width on each axis. Every cube but the coarsest has even lo and
    width, so it is a whole number of parent chunks.
    """

    level: int
    lo: tuple[int, int, int]
    width: int

    @property
    def hi(self) -> tuple[int, int, int]:
        """Exclusive upper chunk coordinate per axis."""
        return (self.lo[0] + self.width, self.lo[1] + self.width, self.lo[2] + self.width)

    def in_parent(self) -> tuple[tuple[int, int, int], tuple[int, int, int]]:
        """(lo, hi) of this cube in the next coarser level's chunk coordinates (exact: lo, hi are even)."""
        lo = tuple(c >> 1 for c in self.lo)
        hi = tuple(c >> 1 for c in self.hi)
        return lo, hi  # type: ignore[return-value]


def half_width(level: int, rings: int) -> int:
    """Half-width in chunks of the cube at `level`: rings at level 0, at least 3 above (see above)."""
    return rings if level == 0 else max(rings, MIN_COARSE_HALF_WIDTH)


def chunk_edge(planet: PlanetSettings) -> float:
    """Edge of a level-0 chunk in Blender units."""
    return CHUNK_CELLS * planet.voxel_size


def snap_step(rings: int) -> int:
    """Chunks a cube moves at a time, at every level: its lower corner stays a multiple of this.

    2 is what nesting needs (a cube must be whole chunks of the next level). With rings enough to keep
    the wider off-centre inside the margins, cubes move by a region's span (REGION_SPAN, 4): their faces
    then follow region borders, so a move adds and removes whole region objects and rewrites only those
    along the faces, instead of rewriting every region it cuts; and half as many moves each rebuild a
    face's worth of chunks whose neighbours changed level. The viewer is then up to 2 chunks off the
    level-0 centre, not 1.
    """
    return REGION_SPAN if rings >= WIDE_SNAP_RINGS else 2


def snap_centre(viewer: Sequence[float], planet: PlanetSettings, rings: int) -> tuple[int, int, int]:
    """Level-0 cube centre for a viewer: per axis, the grid vertex congruent to rings modulo
    snap_step(rings) nearest to it.

    That makes the cube's lower corner a multiple of the step (so even, i.e. aligned to level 1).
    Those vertices are a step apart, so the viewer is at most half a step (in level-0 chunks) from the
    centre on each axis. Ties round up.
    """
    if len(viewer) != 3:
        raise ValueError(f"viewer must have 3 coordinates, got {len(viewer)}")
    edge = chunk_edge(planet)
    step = snap_step(rings)
    offset = rings % step
    centre = []
    for v in viewer:
        v = float(v)
        if not math.isfinite(v):
            raise ValueError(f"viewer position must be finite, got {tuple(viewer)!r}")
        centre.append(step * math.floor((v / edge - offset) / step + 0.5) + offset)
    return (centre[0], centre[1], centre[2])


def centre_position(centre: Sequence[int], planet: PlanetSettings) -> tuple[float, float, float]:
    """Planet-space position of a level-0 cube centre returned by snap_centre."""
    edge = chunk_edge(planet)
    return (centre[0] * edge, centre[1] * edge, centre[2] * edge)


def _parent_centre(child_centre: int, parent_half: int, step: int) -> int:
    """Parent cube centre nearest to the child's centre, congruent to parent_half modulo step (so the
    parent's lower corner is a multiple of the step). Ties round up.

    child_centre is in child chunks, i.e. half parent chunks. With step 2 the result is within one
    parent chunk of the child's centre (half a chunk when the child centre is odd), which with
    half-widths >= 3 leaves a margin of at least one parent chunk around the child cube on every side.
    With step 4 it is within two (1.5 for odd rings, 1 for rings = 2 mod 4), which rings >= 5 covers
    the same way (rings >= WIDE_SNAP_RINGS, to spare more).
    """
    offset = parent_half % step
    return step * ((child_centre - 2 * offset + step) // (2 * step)) + offset


def outer_lattice_radius(planet: PlanetSettings) -> float:
    """Outer radius in level-0 voxels, enlarged by the margin (keeps borderline chunks)."""
    return planet.outer_radius / planet.voxel_size * (1.0 + RADIUS_MARGIN)


def inner_lattice_radius(planet: PlanetSettings) -> float:
    """Inner radius in level-0 voxels, shrunk by the margin (keeps borderline chunks)."""
    return planet.inner_radius / planet.voxel_size * (1.0 - RADIUS_MARGIN)


def covers_planet(cube: LevelCube, planet: PlanetSettings) -> bool:
    """Whether the cube contains the whole outer sphere (so no coarser level is needed)."""
    r = outer_lattice_radius(planet)
    s = CHUNK_CELLS << cube.level
    return all(lo * s <= -r and hi * s >= r for lo, hi in zip(cube.lo, cube.hi))


def whole_planet_level(planet: PlanetSettings) -> int:
    """The coarsest level a plan uses: the last whose voxel is at most the radius / WHOLE_PLANET_VOXELS."""
    return max(0, math.floor(math.log2(max(planet.radius / (WHOLE_PLANET_VOXELS * planet.voxel_size), 1.0))))


def holding_planet(cube: LevelCube, planet: PlanetSettings) -> LevelCube:
    """`cube` grown (lo down, width up, by whole parent chunks: lo and width stay even) to the smallest
    cube that also contains the outer sphere."""
    r = outer_lattice_radius(planet)
    s = CHUNK_CELLS << cube.level
    n = math.ceil(r / s) + 1
    lo = [min(c, -n) for c in cube.lo]
    hi = [max(c, n) for c in cube.hi]
    lo = [v - (v & 1) for v in lo]
    width = max(h - v for v, h in zip(lo, hi))
    width += width & 1
    return LevelCube(cube.level, tuple(lo), width)


def level_cubes(centre: Sequence[int], planet: PlanetSettings, lod: LodSettings) -> tuple[LevelCube, ...]:
    """The nested cubes for a level-0 centre (from snap_centre), finest first.

    Levels are added until one contains the outer sphere, or lod.max_levels is reached; the cube of the
    whole-planet level (whole_planet_level) is grown to contain it, so no plan goes coarser. Each cube
    lies inside the next with at least one chunk of the coarser level on every side, which is what
    makes the tiling 2:1 balanced.
    """
    half = half_width(0, lod.rings)
    cubes = [LevelCube(0, (centre[0] - half, centre[1] - half, centre[2] - half), 2 * half)]
    c = tuple(int(v) for v in centre)
    step = snap_step(lod.rings)
    coarsest = whole_planet_level(planet)
    while len(cubes) < lod.max_levels and not covers_planet(cubes[-1], planet):
        level = len(cubes)
        if level > coarsest:  # the previous level's cube holds the planet instead
            cubes[-1] = holding_planet(cubes[-1], planet)
            break
        half = half_width(level, lod.rings)
        c = tuple(_parent_centre(v, half, step) for v in c)
        cubes.append(LevelCube(level, (c[0] - half, c[1] - half, c[2] - half), 2 * half))
    return tuple(cubes)
