"""What the LOD tests share: hypothesis strategies that draw planets, LOD settings and viewers, the
planets they test on, and the brute-force references (exact integer and rational arithmetic,
independent of the planner's column-wise numpy enumeration) they check the planner against."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
from helpers import PLAIN_LAYERS
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st
from voxel_planets.core.chunks import CHUNK_CELLS
from voxel_planets.core.settings import LodSettings, NoiseSettings, PlanetSettings
from voxel_planets.lod import (
    level_cubes,
    snap_centre,
)


def _noise(amplitude: float) -> NoiseSettings:
    """Smooth fBm from the sea level up (no plains): the bounds these tests check reach the top."""
    return NoiseSettings(frequency=1 / 2000, min_height=0.0, amplitude=amplitude)


SETTINGS = settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
EARTH = PlanetSettings(layers=PLAIN_LAYERS, radius=6_371_000.0, voxel_size=1.0, noise=_noise(8000.0))


# ---------------------------------------------------------------- strategies


@st.composite
def planets(draw, max_cells: float = 1500.0):
    """Small planets: at most max_cells voxels of radius, so brute force stays cheap."""
    voxel = draw(st.sampled_from([0.25, 0.5, 1.0, 1.5, 2.0, 8.0]))
    radius = draw(st.floats(8.0 * voxel, max_cells * voxel))
    amplitude = draw(st.floats(0.0, radius * 0.6))
    return PlanetSettings(layers=PLAIN_LAYERS, radius=radius, voxel_size=voxel, noise=_noise(amplitude))


lods = st.builds(
    LodSettings,
    rings=st.one_of(st.integers(1, 4), st.integers(5, 9)),  # 6 and more: cubes move 4 chunks at a time
    max_levels=st.one_of(st.just(24), st.integers(1, 8)),
    hysteresis=st.floats(0.0, 0.49),
)


@st.composite
def viewers(draw, planet: PlanetSettings):
    """Viewers inside, on, just above and far outside the planet (up to 200 outer radii)."""
    d = np.array(draw(st.tuples(*[st.floats(-1.0, 1.0)] * 3)))
    norm = float(np.linalg.norm(d))
    d = d / norm if norm > 1e-3 else np.array([0.0, 0.0, 1.0])
    where = draw(st.sampled_from(["centre", "inside", "band", "above", "far"]))
    r_in, r_out = planet.inner_radius, planet.outer_radius
    if where == "centre":
        dist = 0.0
    elif where == "inside":
        dist = draw(st.floats(0.0, r_in))
    elif where == "band":
        dist = draw(st.floats(r_in, r_out))
    elif where == "above":
        dist = draw(st.floats(r_out, 3.0 * r_out))
    else:
        dist = draw(st.floats(3.0 * r_out, 200.0 * r_out))
    p = d * dist
    if draw(st.booleans()):  # exactly on chunk borders / vertices: the snapping's tie cases
        half = CHUNK_CELLS * planet.voxel_size / 2.0
        p = np.round(p / half) * half
    return tuple(float(v) for v in p)


@st.composite
def scenes(draw):
    planet = draw(planets())
    return planet, draw(lods), draw(viewers(planet))


# ---------------------------------------------------------------- helpers


def lattice_radii(planet: PlanetSettings, slack: float = 0.0) -> tuple[Fraction, Fraction]:
    """Exact inner and outer radius in voxels, optionally widened by a relative slack."""
    v = Fraction(planet.voxel_size)
    return (
        Fraction(planet.inner_radius) / v * (1 - Fraction(slack)),
        Fraction(planet.outer_radius) / v * (1 + Fraction(slack)),
    )


def box_distances2(key) -> tuple[int, int]:
    """Exact squared min and max distance from the centre to a chunk's closed AABB (voxels)."""
    level, *c = key
    s = CHUNK_CELLS << level
    near = far = 0
    for ci in c:
        lo, hi = ci * s, (ci + 1) * s
        near += max(lo, -hi, 0) ** 2
        far += max(abs(lo), abs(hi)) ** 2
    return near, far


def meets_band(key, r_in: Fraction, r_out: Fraction) -> bool:
    near, far = box_distances2(key)
    return near <= r_out * r_out and far >= r_in * r_in


def cube_region(cubes, level: int):
    """All chunks of `level` in its cube minus the finer cube: the un-culled tiling, level by level."""
    cube = cubes[level]
    if level == 0:
        hole = (cube.lo, cube.lo)
    else:
        hole = cubes[level - 1].in_parent()
    (x0, y0, z0), (x1, y1, z1) = cube.lo, cube.hi
    (hx0, hy0, hz0), (hx1, hy1, hz1) = hole
    for x in range(x0, x1):
        for y in range(y0, y1):
            in_xy = hx0 <= x < hx1 and hy0 <= y < hy1
            for z in range(z0, z1):
                if not (in_xy and hz0 <= z < hz1):
                    yield (level, x, y, z)


def clipped_region(cubes, level: int, r_out: Fraction):
    """cube_region restricted to chunks whose every axis interval meets [-r_out, r_out]: the others lie
    wholly outside the outer sphere's bounding cube, which the brute force may skip."""
    s = CHUNK_CELLS << level
    for k in cube_region(cubes, level):
        if all(ci * s <= r_out and (ci + 1) * s >= -r_out for ci in k[1:]):
            yield k


def ancestors(key, max_level: int):
    level, x, y, z = key
    for lv in range(level + 1, max_level + 1):
        d = lv - level
        yield (lv, x >> d, y >> d, z >> d)


def assert_no_overlap(keys) -> None:
    """Aligned octree cells overlap iff one contains the other."""
    top = max(k[0] for k in keys)
    for k in keys:
        for a in ancestors(k, top):
            assert a not in keys, f"{k} overlaps {a}"


def assert_balanced(keys) -> None:
    """For every face of every chunk, no chunk two or more levels coarser lies across it.

    If a chunk B two levels coarser than A touched a face of A, B would contain A's same-level face
    neighbour cell; the converse (a much finer chunk across A's face) is the same check from its side.
    """
    top = max(k[0] for k in keys)
    for level, x, y, z in keys:
        for dx, dy, dz in ((1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)):
            n = (level, x + dx, y + dy, z + dz)
            for a in ancestors(n, top):
                if a[0] >= level + 2:
                    assert a not in keys, f"{(level, x, y, z)} touches {a}"


def band_points(planet: PlanetSettings, n: int, seed: int) -> np.ndarray:
    """n random points of the band inner_radius <= |p| <= outer_radius, in voxels."""
    rng = np.random.default_rng(seed)
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1)[:, None]
    r = rng.uniform(planet.inner_radius, planet.outer_radius, size=n)
    return d * r[:, None] / planet.voxel_size


def covering_counts(keys, points: np.ndarray, max_level: int) -> np.ndarray:
    """How many chunks contain each point (half-open chunks, so boundary points count once)."""
    counts = np.zeros(len(points), dtype=np.int64)
    for level in range(max_level + 1):
        cells = np.floor(points / float(CHUNK_CELLS << level)).astype(np.int64).tolist()
        counts += [(level, *c) in keys for c in cells]
    return counts


def inside_cube(points: np.ndarray, cube) -> np.ndarray:
    s = float(CHUNK_CELLS << cube.level)
    return np.all((points >= np.array(cube.lo) * s) & (points < np.array(cube.hi) * s), axis=1)


def cubes_for(viewer, planet, lod):
    return level_cubes(snap_centre(viewer, planet, lod.rings), planet, lod)


def by_level(keys) -> dict[int, set]:
    out: dict[int, set] = {}
    for k in keys:
        out.setdefault(k[0], set()).add(k)
    return out
