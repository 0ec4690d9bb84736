"""Ring LOD planner: tiling exactness, 2:1 balance, band culling, hysteresis, diff and hole-free drops.

Reference checks are brute force in exact integer / rational arithmetic, independent of the planner's
column-wise numpy enumeration.
"""

from __future__ import annotations

import math
import time
from fractions import Fraction

import numpy as np
import pytest
from helpers import PLAIN_LAYERS
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from voxel_planets.core.chunks import CHUNK_CELLS, key_array
from voxel_planets.core.settings import LodSettings, NoiseSettings, PlanetSettings
from voxel_planets.lod import (
    Planner,
    centre_position,
    diff,
    droppable,
    level_cubes,
    nearest_first,
    overlap_index_pairs,
    overlap_pairs,
    overlapping,
    plan,
    plan_at,
    replacements,
    snap_centre,
    snap_step,
)
from voxel_planets.schedule.drops import DropIndex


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


# ---------------------------------------------------------------- the cubes


@SETTINGS
@given(scenes())
def test_cubes_nest_with_margin(scene):
    planet, lod, viewer = scene
    cubes = cubes_for(viewer, planet, lod)
    assert cubes[0].width == 2 * lod.rings
    assert all(c.width == 2 * max(lod.rings, 3) for c in cubes[1:])
    assert [c.level for c in cubes] == list(range(len(cubes)))
    # The viewer is within half a snapping step (1 or 2 level-0 chunks) of the level-0 cube's centre.
    edge = CHUNK_CELLS * planet.voxel_size
    step = snap_step(lod.rings)
    centre = centre_position(snap_centre(viewer, planet, lod.rings), planet)
    assert all(abs(v - c) <= step / 2 * edge * (1 + 1e-9) for v, c in zip(viewer, centre))
    for child, parent in zip(cubes, cubes[1:]):
        assert all(c % 2 == 0 for c in child.lo) and child.width % 2 == 0  # whole parent chunks
        assert all(c % step == 0 for c in child.lo)  # a cube moves a whole step at a time
        lo, hi = child.in_parent()
        # One parent chunk of margin on every side: level L never touches level L + 2.
        assert all(p + 1 <= c for p, c in zip(parent.lo, lo)), (child, parent)
        assert all(c <= p - 1 for p, c in zip(parent.hi, hi)), (child, parent)
    # Levels stop when the coarsest cube holds the outer sphere (give or take the planner's tiny
    # conservative margin, which may add one level when a cube face touches the sphere), or at the cap.
    _, r_out = lattice_radii(planet)
    _, r_loose = lattice_radii(planet, 1e-6)

    def holds(cube, r):
        s = CHUNK_CELLS << cube.level
        return all(lo * s <= -r and hi * s >= r for lo, hi in zip(cube.lo, cube.hi))

    assert not any(holds(c, r_loose) for c in cubes[:-1])
    assert holds(cubes[-1], r_out) or len(cubes) == lod.max_levels


# ---------------------------------------------------------------- the plan


@SETTINGS
@given(scenes())
def test_plan_is_band_of_the_tiling(scene):
    """Per level, the plan is exactly (cube minus finer cube) intersected with the band."""
    planet, lod, viewer = scene
    keys = plan(viewer, planet, lod)
    cubes = cubes_for(viewer, planet, lod)
    exact_in, exact_out = lattice_radii(planet)
    loose_in, loose_out = lattice_radii(planet, 1e-6)
    got = by_level(keys)
    assert set(got) <= set(range(len(cubes)))
    for level in range(len(cubes)):
        candidates = list(clipped_region(cubes, level, loose_out))
        must = {k for k in candidates if meets_band(k, exact_in, exact_out)}
        may = {k for k in candidates if meets_band(k, loose_in, loose_out)}
        mine = got.get(level, set())
        assert must <= mine, sorted(must - mine)[:5]
        assert mine <= may, sorted(mine - may)[:5]


@SETTINGS
@given(scenes())
def test_plan_tiles_the_band(scene):
    """Checked on the plan alone: no overlaps, 2:1 balance, every band point in exactly one chunk."""
    planet, lod, viewer = scene
    keys = plan(viewer, planet, lod)
    cubes = cubes_for(viewer, planet, lod)
    points = band_points(planet, 300, seed=len(keys))
    inside = inside_cube(points, cubes[-1])
    if len(cubes) < lod.max_levels:
        assert inside.all()  # the coarsest cube holds the whole outer sphere
    if not keys:
        assert not inside.any()
        return
    assert_no_overlap(keys)
    assert_balanced(keys)
    counts = covering_counts(keys, points, len(cubes) - 1)
    assert (counts[inside] == 1).all()
    assert (counts[~inside] == 0).all()
    assert all(type(v) is int for k in keys for v in k)


@SETTINGS
@given(scenes())
def test_untruncated_tiling_is_balanced(scene):
    """2:1 already holds before band culling, so culling (which only removes chunks) keeps it."""
    planet, lod, viewer = scene
    lod = LodSettings(lod.rings, min(lod.max_levels, 6), lod.hysteresis)
    cubes = cubes_for(viewer, planet, lod)
    tiling = {k for level in range(len(cubes)) for k in cube_region(cubes, level)}
    assert_no_overlap(tiling)
    assert_balanced(tiling)
    volume = sum((CHUNK_CELLS << k[0]) ** 3 for k in tiling)
    assert volume == (cubes[-1].width * (CHUNK_CELLS << cubes[-1].level)) ** 3  # no holes either


def bumpy_elevation(p: np.ndarray, bound: float, radius: float) -> np.ndarray:
    """A deterministic stand-in for the noise, in [0, bound], varying on chunk scales, with wide
    plateaus at both 0 and bound so the surface really runs along both faces of the band."""
    k = 9.0 / radius
    wave = np.sin(k * p[..., 0] + 0.3) * np.sin(1.7 * k * p[..., 1] + 1.1) * np.sin(2.3 * k * p[..., 2])
    return bound * np.clip(0.5 + wave, 0.0, 1.0)


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.floats(150.0, 600.0),
    st.sampled_from([1.0, 2.0]),
    st.floats(0.0, 0.5),
    st.integers(1, 3),
    st.floats(0.0, 1.6),
    st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1)),
)
def test_band_culling_keeps_every_surface_chunk(radius, voxel, amp_frac, rings, height, direction):
    """Brute force: every chunk of the un-culled tiling whose 17^3 samples change sign is planned."""
    planet = PlanetSettings(layers=PLAIN_LAYERS, radius=radius, voxel_size=voxel, noise=_noise(amp_frac * radius))
    lod = LodSettings(rings=rings)
    d = np.array(direction)
    d = d / np.linalg.norm(d) if np.linalg.norm(d) > 1e-3 else np.array([0.0, 0.6, 0.8])
    viewer = tuple(d * height * planet.outer_radius)
    keys = plan(viewer, planet, lod)
    cubes = cubes_for(viewer, planet, lod)
    _, r_out = lattice_radii(planet, 1e-6)
    grid = np.arange(CHUNK_CELLS + 1, dtype=np.float64)
    local = np.stack(np.meshgrid(grid, grid, grid, indexing="ij"), axis=-1).reshape(-1, 3)
    bound = planet.noise.elevation_bound
    checked = 0
    for level in range(len(cubes)):
        chunks = list(clipped_region(cubes, level, r_out))
        if not chunks:
            continue
        origins = np.array([k[1:] for k in chunks], dtype=np.float64) * (CHUNK_CELLS << level)
        samples = (origins[:, None, :] + local[None, :, :] * (1 << level)) * voxel  # Blender units
        density = np.linalg.norm(samples, axis=-1) - radius - bumpy_elevation(samples, bound, radius)
        surface = (density.min(axis=1) <= 0) & (density.max(axis=1) >= 0)
        for k, has_surface in zip(chunks, surface):
            if has_surface:
                checked += 1
                assert k in keys, k
    if len(cubes) < lod.max_levels:
        assert checked > 0  # the whole planet is tiled, so some chunk carries the surface


@SETTINGS
@given(scenes(), st.floats(-0.49, 0.49), st.floats(-0.49, 0.49), st.floats(-0.49, 0.49))
def test_plan_is_deterministic_and_piecewise_constant(scene, fx, fy, fz):
    planet, lod, viewer = scene
    a = plan(viewer, planet, lod)
    assert a == plan(tuple(viewer), planet, lod)
    # Any point of the same snapping cell (within one chunk of the centre) gets the same plan.
    centre = snap_centre(viewer, planet, lod.rings)
    pos = centre_position(centre, planet)
    edge = CHUNK_CELLS * planet.voxel_size
    other = (pos[0] + 2 * fx * edge, pos[1] + 2 * fy * edge, pos[2] + 2 * fz * edge)
    assert snap_centre(other, planet, lod.rings) == centre
    assert plan(other, planet, lod) == a == plan_at(centre, planet, lod)


def test_far_viewer_is_fast_and_still_sees_the_planet():
    planet = PlanetSettings(layers=PLAIN_LAYERS, radius=50_000.0, voxel_size=8.0, noise=_noise(1000.0))
    lod = LodSettings(rings=4, max_levels=24)
    viewer = (0.0, 0.0, 100.0 * planet.radius)
    start = time.perf_counter()
    keys = plan(viewer, planet, lod)
    elapsed = time.perf_counter() - start
    assert elapsed < 0.5
    assert keys and min(k[0] for k in keys) > 0  # the level-0 cube holds no surface
    cubes = cubes_for(viewer, planet, lod)
    assert len(cubes) < lod.max_levels
    points = band_points(planet, 400, seed=1)
    assert (covering_counts(keys, points, len(cubes) - 1) == 1).all()
    assert_no_overlap(keys)
    assert_balanced(keys)


def test_earth_plans_exactly_with_int_keys():
    viewer = (0.0, 0.0, EARTH.radius + 100.0)
    lod = LodSettings(rings=4, max_levels=24)
    start = time.perf_counter()
    keys = plan(viewer, EARTH, lod)
    elapsed = time.perf_counter() - start
    assert elapsed < 0.5
    assert all(type(v) is int for k in keys for v in k)
    cubes = cubes_for(viewer, EARTH, lod)
    assert len(cubes) < lod.max_levels  # the coarsest level holds the whole planet
    # Level 0 is the full cube (the camera sits inside the 8 km band) around the viewer's chunk.
    level0 = {k for k in keys if k[0] == 0}
    assert level0 == set(cube_region(cubes, 0))
    assert (0, 0, 0, math.floor((EARTH.radius + 100.0) / CHUNK_CELLS)) in level0
    assert_no_overlap(keys)
    assert_balanced(keys)
    points = band_points(EARTH, 300, seed=2)
    near = np.array(viewer) + np.random.default_rng(3).uniform(-3000, 3000, size=(300, 3))
    r = np.linalg.norm(near, axis=1)
    near = near[(r >= EARTH.inner_radius) & (r <= EARTH.outer_radius)]
    both = np.concatenate([points, near])
    assert (covering_counts(keys, both, len(cubes) - 1) == 1).all()
    # Exactness: the planner's float band test agrees with exact integer arithmetic on every level.
    exact_in, exact_out = lattice_radii(EARTH)
    loose_in, loose_out = lattice_radii(EARTH, 2e-9)
    for mine in by_level(keys).values():
        assert all(meets_band(k, loose_in, loose_out) for k in mine)
    for level in range(min(len(cubes), 4)):
        must = {k for k in cube_region(cubes, level) if meets_band(k, exact_in, exact_out)}
        assert must <= by_level(keys).get(level, set())


def test_earth_from_far_away_with_enough_levels():
    lod = LodSettings(rings=4, max_levels=32)
    viewer = (100.0 * EARTH.radius, 0.0, 0.0)
    keys = plan(viewer, EARTH, lod)
    cubes = cubes_for(viewer, EARTH, lod)
    assert len(cubes) < lod.max_levels and keys
    assert (covering_counts(keys, band_points(EARTH, 200, seed=4), len(cubes) - 1) == 1).all()


def test_capped_levels_keep_what_fits():
    planet = PlanetSettings(layers=PLAIN_LAYERS, radius=50_000.0, voxel_size=8.0, noise=_noise(1000.0))
    lod = LodSettings(rings=4, max_levels=3)
    viewer = (0.0, 0.0, planet.radius + 10.0)
    keys = plan(viewer, planet, lod)
    assert keys and max(k[0] for k in keys) <= 2
    assert_no_overlap(keys)
    assert_balanced(keys)


def test_bad_viewer_is_rejected():
    planet = PlanetSettings(layers=PLAIN_LAYERS, radius=20000.0, voxel_size=32.0, noise=_noise(600.0))
    lod = LodSettings(rings=4, max_levels=24)
    with pytest.raises(ValueError):
        plan((0.0, float("nan"), 0.0), planet, lod)
    with pytest.raises(ValueError):
        plan((0.0, 0.0), planet, lod)


# ---------------------------------------------------------------- frustum


@SETTINGS
@given(scenes(), st.lists(st.tuples(*[st.floats(-1, 1)] * 3, st.floats(-2, 2)), min_size=1, max_size=6))
def test_frustum_culling_drops_only_chunks_outside_a_plane(scene, raw_planes):
    planet, lod, viewer = scene
    scale = planet.outer_radius
    planes = [(a, b, c, d * scale) for a, b, c, d in raw_planes]
    full = plan(viewer, planet, lod)
    assert plan(viewer, planet, lod, planes) == full  # culling is off by default
    culled_lod = LodSettings(lod.rings, lod.max_levels, lod.hysteresis, frustum_culling=True)
    culled = plan(viewer, planet, culled_lod, planes)
    assert culled <= full
    assert plan(viewer, planet, culled_lod) == full  # no frustum given: nothing to cull

    def corner_values(k):
        s = (CHUNK_CELLS << k[0]) * planet.voxel_size
        lo = np.array(k[1:], dtype=np.float64) * s
        corners = lo + s * np.array([[i, j, m] for i in (0, 1) for j in (0, 1) for m in (0, 1)])
        return corners @ np.array(planes)[:, :3].T + np.array(planes)[:, 3]  # (8, planes)

    tol = 1e-6 * scale
    for k in full:
        values = corner_values(k)
        if k in culled:
            assert (values.max(axis=0) >= -tol).all(), k
        else:
            assert (values.max(axis=0) < tol).any(), k


# ---------------------------------------------------------------- hysteresis


@SETTINGS
@given(scenes(), st.lists(st.tuples(*[st.floats(-2.5, 2.5)] * 3), min_size=1, max_size=25))
def test_planner_hysteresis(scene, steps):
    planet, lod, viewer = scene
    edge = CHUNK_CELLS * planet.voxel_size
    margin = lod.hysteresis * edge * (1 - 1e-9)
    planner = Planner()
    current = planner.update(viewer, planet, lod)
    assert current == plan(viewer, planet, lod) and planner.anchor == viewer
    pos = np.array(viewer)
    for step in steps:
        pos = pos + np.array(step) * edge
        version, anchor = planner.version, np.array(planner.anchor)
        got = planner.update(tuple(pos), planet, lod)
        if np.max(np.abs(pos - anchor)) < margin:  # the documented guarantee
            assert got is current and planner.version == version
            assert planner.anchor == tuple(anchor)
        centre = np.array(centre_position(planner.centre, planet))
        assert np.max(np.abs(pos - centre)) < snap_step(lod.rings) / 2 * edge + margin + 1e-6 * edge
        assert got == plan_at(planner.centre, planet, lod)
        if planner.anchor == tuple(pos):  # it re-planned: the plan snaps to the viewer
            assert got == plan(tuple(pos), planet, lod)
        if got is not current:
            assert planner.version == version + 1 and planner.anchor == tuple(pos)
            current = got


@SETTINGS
@given(planets(), st.integers(1, 8), st.floats(0.05, 0.49), st.integers(0, 2), st.floats(0.0, 0.99))
def test_no_thrash_at_a_border(planet, rings, hysteresis, axis, jitter_frac):
    """A viewer jittering across a snapping border by less than the margin re-plans at most once."""
    lod = LodSettings(rings=rings, hysteresis=hysteresis)
    edge = CHUNK_CELLS * planet.voxel_size
    step = snap_step(rings)
    border = rings % step + step // 2  # snapping borders sit half a step from the cube centres
    base = [planet.radius * 0.3, -planet.radius * 0.2, planet.radius * 0.7]
    base[axis] = (step * 5 + border) * edge
    jitter = jitter_frac * hysteresis * edge / 2  # amplitude < margin / 2, so swings < margin
    planner = Planner()
    planner.update(tuple(base), planet, lod)
    start = planner.version
    for i in range(20):
        p = list(base)
        p[axis] += jitter if i % 2 else -jitter
        planner.update(tuple(p), planet, lod)
    assert planner.version - start <= 1


@SETTINGS
@given(scenes(), st.lists(st.tuples(*[st.floats(-3, 3)] * 3), min_size=1, max_size=15))
def test_zero_hysteresis_planner_matches_plan(scene, steps):
    planet, lod, viewer = scene
    lod = LodSettings(lod.rings, lod.max_levels, 0.0)
    edge = CHUNK_CELLS * planet.voxel_size
    planner = Planner()
    pos = np.array(viewer)
    for step in steps:
        pos = pos + np.array(step) * edge
        assert planner.update(tuple(pos), planet, lod) == plan(tuple(pos), planet, lod)


def test_planner_replans_on_settings_change():
    planet = PlanetSettings(layers=PLAIN_LAYERS, radius=2000.0, voxel_size=2.0)
    viewer = (0.0, 0.0, 2100.0)
    planner = Planner()
    a = planner.update(viewer, planet, LodSettings(rings=2))
    assert planner.update(viewer, planet, LodSettings(rings=2)) is a
    b = planner.update(viewer, planet, LodSettings(rings=3))
    assert b == plan(viewer, planet, LodSettings(rings=3)) != a
    bigger = PlanetSettings(layers=PLAIN_LAYERS, radius=2500.0, voxel_size=2.0)
    c = planner.update(viewer, bigger, LodSettings(rings=3))
    assert c == plan(viewer, bigger, LodSettings(rings=3))


def test_planner_reapplies_a_changed_frustum():
    planet = PlanetSettings(layers=PLAIN_LAYERS, radius=2000.0, voxel_size=2.0)
    lod = LodSettings(rings=4, max_levels=24, frustum_culling=True)
    viewer = (0.0, 0.0, 2100.0)
    planner = Planner()
    left = [(1.0, 0.0, 0.0, 0.0)]
    right = [(-1.0, 0.0, 0.0, 0.0)]
    a = planner.update(viewer, planet, lod, left)
    assert a == plan(viewer, planet, lod, left)
    assert planner.update(viewer, planet, lod, left) is a
    b = planner.update(viewer, planet, lod, right)
    assert b == plan(viewer, planet, lod, right) != a
    assert planner.anchor == viewer


# ---------------------------------------------------------------- diff and hole-free drops


def boxes(keys) -> tuple[np.ndarray, np.ndarray]:
    """Lattice AABBs (lo, hi) of keys as int64 arrays (small planets only)."""
    arr = np.array([tuple(k) for k in keys], dtype=np.int64).reshape(-1, 4)
    size = np.int64(CHUNK_CELLS) << arr[:, 0]
    lo = arr[:, 1:] * size[:, None]
    return lo, lo + size[:, None]


def overlap_matrix(a, b) -> np.ndarray:
    """Brute force: [i, j] is whether chunk a[i] and chunk b[j] share volume."""
    alo, ahi = boxes(a)
    blo, bhi = boxes(b)
    return np.all((alo[:, None, :] < bhi[None, :, :]) & (blo[None, :, :] < ahi[:, None, :]), axis=2)


@st.composite
def plan_pairs(draw):
    """A plan and its successor after a small move, a teleport or a settings change."""
    planet, lod, viewer = draw(scenes())
    edge = CHUNK_CELLS * planet.voxel_size
    kind = draw(st.sampled_from(["move", "teleport", "rings"]))
    lod2 = lod
    if kind == "move":
        step = draw(st.tuples(*[st.floats(-4, 4)] * 3))
        viewer2 = tuple(v + s * edge for v, s in zip(viewer, step))
    elif kind == "teleport":
        viewer2 = draw(viewers(planet))
    else:
        viewer2 = viewer
        lod2 = LodSettings(rings=draw(st.integers(1, 4)), max_levels=lod.max_levels)
    return planet, plan(viewer, planet, lod), plan(viewer2, planet, lod2), viewer2


@SETTINGS
@given(plan_pairs())
def test_diff_applies_and_is_nearest_first(pair):
    planet, prev, nxt, viewer = pair
    to_build, to_drop = diff(prev, nxt, viewer, planet)
    assert (prev - to_drop) | set(to_build) == nxt
    assert len(set(to_build)) == len(to_build) and not set(to_build) & prev
    assert to_drop == prev - nxt
    u = np.array(viewer) / planet.voxel_size

    def dist(k):
        lo, hi = (b[0].astype(float) for b in boxes([k]))
        return float(np.linalg.norm(np.maximum(np.maximum(lo - u, u - hi), 0.0)))

    d = [dist(k) for k in to_build]
    assert all(a <= b * (1 + 1e-12) + 1e-9 for a, b in zip(d, d[1:]))
    assert nearest_first(reversed(to_build), viewer, planet) == to_build  # order is input-independent


@SETTINGS
@given(plan_pairs(), st.randoms(use_true_random=False))
def test_streaming_with_droppable_never_opens_a_hole(pair, rnd):
    planet, prev, nxt, viewer = pair
    to_build, to_drop = diff(prev, nxt, viewer, planet)
    top = max((k[0] for k in prev | nxt), default=0)
    points = band_points(planet, 200, seed=len(prev))
    # Points where both plans have a chunk must stay covered throughout (elsewhere a cap or a teleport
    # legitimately changes what is covered).
    was_covered = (covering_counts(prev, points, top) > 0) & (covering_counts(nxt, points, top) > 0)
    nxt_list = sorted(nxt)
    # Replacement maps agree with brute-force geometric overlap.
    mapping = overlapping(to_drop, to_build)
    some = sorted(to_drop)[:40]
    if some and nxt_list:
        brute = overlap_matrix(some, nxt_list)
        for k, row in zip(some, brute):
            expected = frozenset(n for n, hit in zip(nxt_list, row) if hit)
            assert replacements(k, nxt) == expected == mapping[k]
    order = list(to_build)
    rnd.shuffle(order)  # the streamer may finish builds in any order
    ready = set(prev & nxt)
    displayed = set(prev)
    remaining = set(to_drop)
    batch = max(1, len(order) // 8)
    for i in range(0, len(order) + 1, batch):
        ready.update(order[i : i + batch])
        displayed.update(order[i : i + batch])
        gone = droppable(remaining, ready, nxt)
        assert gone <= remaining
        if gone and nxt_list:  # everything of the next plan overlapping a removed chunk is built
            hits = overlap_matrix(sorted(gone), nxt_list).any(axis=0)
            assert all(n in ready for n, hit in zip(nxt_list, hits) if hit)
        remaining -= gone
        displayed -= gone
        assert (covering_counts(displayed, points, top)[was_covered] > 0).all()
    assert not remaining and displayed == nxt


@SETTINGS
@given(plan_pairs(), st.randoms(use_true_random=False))
def test_drop_index_answers_as_droppable_while_chunks_arrive(pair, rnd):
    """The stream's incremental DropIndex frees exactly the leftovers droppable() frees, arrival by
    arrival, with some kept chunks rebuilt (leftovers that are pending themselves, as after a transition
    change)."""
    planet, prev, nxt, viewer = pair
    to_build, to_drop = diff(prev, nxt, viewer, planet)
    kept = sorted(prev & nxt)
    rebuilt = set(rnd.sample(kept, len(kept) // 3))
    pending = set(to_build) | rebuilt
    leftovers = set(to_drop) | rebuilt
    index = DropIndex()
    index.build(leftovers, pending)
    order = sorted(pending)
    rnd.shuffle(order)
    shown = set(leftovers)
    for key in [None, *order]:
        if key is not None:
            pending.discard(key)
            shown.discard(key)  # arrived: valid now, no longer a leftover
            index.arrived(key)
        freed = index.take_free()
        assert freed == droppable(shown, nxt - pending, nxt)
        shown -= freed
    assert not shown


@SETTINGS
@given(plan_pairs())
def test_vectorised_overlap_pairs_are_the_pairs_found_one_at_a_time(pair):
    _, prev, nxt, _ = pair
    old, new = sorted(prev), sorted(nxt)
    i, j = overlap_index_pairs(key_array(old), key_array(new))
    assert len(i) == len(set(zip(i.tolist(), j.tolist())))  # each pair once
    assert sorted((old[a], new[b]) for a, b in zip(i.tolist(), j.tolist())) == sorted(
        (o, n) for o, n in overlap_pairs(set(old), set(new)))


def test_drop_index_beyond_the_packed_range_frees_as_droppable():
    """Chunk coordinates too large for the vectorised codes take the one-at-a-time path."""
    far = 1 << 21
    coarse = (1, far, 0, 0)
    fine = [(0, 2 * far + x, y, z) for x in (0, 1) for y in (0, 1) for z in (0, 1)]
    assert overlap_index_pairs(key_array([coarse]), key_array(fine)) is None
    index = DropIndex()
    index.build({coarse, fine[0]}, fine)  # fine[0] is rebuilt: its own leftover
    assert index.take_free() == set()
    for key in fine[:-1]:
        index.arrived(key)
        assert index.take_free() == set()
    index.arrived(fine[-1])
    assert index.take_free() == {coarse}


def test_droppable_waits_for_all_finer_replacements():
    coarse = (1, 0, 0, 0)
    fine = [(0, x, y, z) for x in (0, 1) for y in (0, 1) for z in (0, 1)]
    nxt = frozenset(fine[:5])  # three children culled: no surface there
    assert replacements(coarse, nxt) == nxt
    assert droppable({coarse}, set(fine[:4]), nxt) == frozenset()
    assert droppable({coarse}, set(fine[:5]), nxt) == {coarse}
    # Finer old chunks replaced by one coarser chunk wait for it, then all go at once.
    assert droppable(set(fine), set(), {coarse}) == frozenset()
    assert droppable(set(fine), {coarse}, {coarse}) == set(fine)
    # A chunk nothing replaces (e.g. now outside the frustum) goes at once.
    assert droppable({(0, 9, 9, 9)}, set(), nxt) == {(0, 9, 9, 9)}
    # A key present on both sides overlaps itself (a stale copy is never dropped before it is ready).
    assert overlapping({coarse}, {coarse}) == {coarse: frozenset({coarse})}
    assert droppable({coarse}, set(), {coarse}) == frozenset()


@SETTINGS
@given(st.lists(st.tuples(st.integers(0, 30), *[st.integers(-(2**40), 2**40)] * 3), max_size=40))
def test_key_array_holds_the_keys_exactly(rows):
    keys = [tuple(row) for row in rows]
    arr = key_array(iter(keys))  # any iterable, as a plan's frozenset
    assert arr.dtype == np.int64 and arr.shape == (len(keys), 4)
    assert arr.tolist() == [list(k) for k in keys]
