"""Ring LOD planner: tiling exactness, 2:1 balance, band culling, frustum culling and hysteresis. Plan
diffs and hole-free drops are in test_lod_drops.py, the strategies and brute-force references in
lod_cases.py."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from helpers import PLAIN_LAYERS
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from lod_cases import (
    EARTH,
    SETTINGS,
    _noise,
    assert_balanced,
    assert_no_overlap,
    band_points,
    by_level,
    clipped_region,
    covering_counts,
    cube_region,
    cubes_for,
    inside_cube,
    lattice_radii,
    meets_band,
    planets,
    scenes,
)
from voxel_planets.core.chunks import CHUNK_CELLS
from voxel_planets.core.settings import LodSettings, PlanetSettings
from voxel_planets.lod import (
    Planner,
    centre_position,
    plan,
    plan_at,
    snap_centre,
    snap_step,
    whole_planet_level,
)

# ---------------------------------------------------------------- the cubes


@SETTINGS
@given(scenes())
def test_cubes_nest_with_margin(scene):
    planet, lod, viewer = scene
    cubes = cubes_for(viewer, planet, lod)
    widths = [2 * lod.rings] + [2 * max(lod.rings, 3)] * (len(cubes) - 1)
    assert [c.width for c in cubes[:-1]] == widths[:-1]
    assert cubes[-1].width >= widths[-1]  # the coarsest may be grown to hold the planet
    assert [c.level for c in cubes] == list(range(len(cubes)))
    assert cubes[-1].level <= whole_planet_level(planet)  # never coarser than a sixteenth of the radius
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
