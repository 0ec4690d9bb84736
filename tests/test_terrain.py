"""Terrain layers: continents, ridges, domain warping (overhangs), terraces, caves, erosion and craters,
in both backends."""

from dataclasses import replace

import numpy as np
import pytest
from helpers import chunk_boxes, digest, surface_keys
from voxel_planets.core.chunks import chunk_origin_array, chunk_step
from voxel_planets.core.settings import CRATER_RADIUS, CRATER_REACH, NoiseSettings, PlanetSettings, TerrainLayers
from voxel_planets.gpu.gl_backend import GlBackend
from voxel_planets.gpu.noise_params import noise_params
from voxel_planets.gpu.reference import ReferenceBackend, apron_read, density_grid
from voxel_planets.gpu.reference_density import density
from voxel_planets.gpu.reference_mc import chunk_mesh_arrays
from voxel_planets.gpu.reference_transvoxel import sibling_faces

from benchmarks.craters import MOON_TEST, crater_dents
from benchmarks.terrain_stats import erosion_slope_ratios, surface_radii

OFF = dict(continents=False, ridges=False, erosion=False)  # the layers a default planet has on
BASE = PlanetSettings(radius=300.0, voxel_size=4.0, layers=TerrainLayers(**OFF),
                      noise=NoiseSettings(seed=5, frequency=1 / 200, amplitude=20.0, octaves=4, min_height=0.0))
LAYERS = TerrainLayers(  # every layer off (each test turns on its own), with settings fit for this planet
    **OFF, continent_frequency=1 / 300, ocean_depth=25.0, ridge_height=15.0, warp_frequency=1 / 80,
    warp_amplitude=60.0, terrace_step=6.0, cave_frequency=1 / 40, cave_thickness=0.2,
    cave_depth_min=8.0, cave_depth_max=60.0, crater_frequency=1 / 150, crater_depth=0.4,
)
ALL = dict(continents=True, ridges=True, warp=True, terraces=True, caves=True, erosion=True, craters=True)


def with_layers(**on) -> PlanetSettings:
    return replace(BASE, layers=replace(LAYERS, **on))


@pytest.mark.parametrize("layer", ["continents", "ridges", "warp", "terraces", "caves", "erosion", "craters", "all"])
def test_gpu_and_reference_agree_for_every_layer(gl, layer):
    planet = with_layers(**(ALL if layer == "all" else {layer: True}))
    keys = surface_keys(planet, 0, 24) + surface_keys(planet, 2)
    tolerance = 1e-4 * planet.land_bound
    for key, grid in zip(keys, gl.density_grids(keys, planet)):
        assert np.abs(grid - density_grid(key, planet)).max() <= tolerance, key
    gpu, ref = gl.generate(keys, planet), ReferenceBackend().generate(keys, planet)
    assert sum(m.triangle_count for m in gpu) > 500
    for g, r in zip(gpu, ref):
        assert g.triangle_count == r.triangle_count, g.key
        if g.vertex_count:
            assert np.abs(g.positions - r.positions).max() <= 1e-4 * planet.voxel_size * chunk_step(g.key)


@pytest.mark.parametrize("layer", ["plain", "all"])
def test_skipping_the_noise_where_no_vertex_reads_it_changes_no_mesh(gl, layer):
    """Samples far outside the shell that holds all surface get their distance to it instead of the
    noise (noise_params.SHELL_SKIP_STEPS), and apron samples no normal reads (reference.apron_read) their
    nearest surface sample's value: no vertex or normal reads either, so every mesh is bit-identical to
    evaluating the noise everywhere, transition cells included."""
    planet = with_layers(**(ALL if layer == "all" else {}))
    keys = surface_keys(planet, 0, 48) + surface_keys(planet, 1, 16) + surface_keys(planet, 2)
    masks = [(i * 37) % 64 for i in range(len(keys))]  # every face pattern, with and without transitions
    full = GlBackend(shell_skip_steps=None)
    try:
        exact = full.generate(keys, planet, transitions=masks)
    finally:
        full.close()
    assert sum(m.triangle_count for m in exact) > 500
    assert digest(gl.generate(keys, planet, transitions=masks)) == digest(exact)

    skipped = total = apron = apron_total = 0
    reference = ReferenceBackend().generate(keys, planet, transitions=masks)
    for key, mask, mesh in zip(keys, masks, reference):
        fast, slow = density_grid(key, planet), density_grid(key, planet, skip_steps=None)
        surface = (slice(1, -1),) * 3
        np.testing.assert_array_equal(fast[surface] < 0, slow[surface] < 0)
        read = apron_read(fast[surface] < 0)
        np.testing.assert_array_equal(fast[read] < 0, slow[read] < 0)
        skipped, total = skipped + int((fast[surface] != slow[surface]).sum()), total + fast[surface].size
        apron, apron_total = apron + int(read.sum()), apron_total + fast.size - fast[surface].size
        pos, nrm, tri, *_ = chunk_mesh_arrays(slow, planet.voxel_size * chunk_step(key), mask, sibling_faces(key))
        np.testing.assert_array_equal(mesh.positions, pos)
        np.testing.assert_array_equal(mesh.normals, nrm)
        np.testing.assert_array_equal(mesh.triangles, tri)
    assert skipped > 0.2 * total  # the saving is real: these chunks all meet the surface band
    assert 0 < apron < 0.25 * apron_total  # most of the apron is never read, and some of it is


@pytest.mark.parametrize("layer", ["continents", "all"])
def test_the_open_sea_leaves_the_terrain_out_and_keeps_every_bit(gl, layer):
    """Where the continents' mask is 0 the terrain is multiplied away, so noise.glsl and the reference
    evaluate its octaves (and warp) only where there is land: a sea-floor sample is the sphere plus the
    ocean depth to the bit, on the GPU as in the reference."""
    from voxel_planets.gpu.noise_params import CONTINENT, SEED_CONTINENT
    from voxel_planets.gpu.reference import _OFFSETS
    from voxel_planets.gpu.reference_density import noise_at, smoothstep

    on = ALL if layer == "all" else dict(continents=True, ridges=True, erosion=True, warp=True)
    planet = with_layers(**on)
    params = noise_params(planet)
    keys = surface_keys(planet, 0, 48) + surface_keys(planet, 1, 16)
    sea = floors = 0
    surface = (slice(1, -1),) * 3  # the apron's samples no normal reads are left unset
    for key, grid in zip(keys, gl.density_grids(keys, planet)):
        grid, lattice = grid[surface], (chunk_origin_array(key) + _OFFSETS * chunk_step(key))[surface]
        th = params.layer["continent_threshold"]
        land = smoothstep(th - np.float32(0.15), th + np.float32(0.15),
                          noise_at(lattice, params, CONTINENT, params.seeds[SEED_CONTINENT]))
        g = lattice.astype(np.float64) * planet.voxel_size
        sphere = (np.sqrt((g * g).sum(axis=-1)) - planet.radius).astype(np.float32)
        open_sea = land == 0
        np.testing.assert_array_equal(grid[open_sea], density_grid(key, planet)[surface][open_sea])
        if layer == "continents":  # no layer after the continents: the sea floor is flat
            floor = open_sea & (np.abs(sphere + params.layer["ocean_depth"]) < planet.voxel_size * chunk_step(key))
            np.testing.assert_array_equal(grid[floor], sphere[floor] + params.layer["ocean_depth"])
            floors += int(floor.sum())
        sea += int(open_sea.sum())
    assert sea > 10000 and floors > (100 if layer == "continents" else -1)  # these chunks reach the open sea


def crossings_along_rays(planet, rays=600, step=0.25):
    """Sign changes of the density along rays from the centre through the whole surface band."""
    rng = np.random.default_rng(1)
    d = rng.normal(size=(rays, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    radii = np.arange(planet.inner_radius - 2, planet.outer_radius + 2, step * planet.voxel_size)
    points = d[:, None, :] * radii[None, :, None] / planet.voxel_size
    # Density is defined on the integer lattice; sample it there (nearest lattice point along the ray).
    values = density(np.round(points).astype(np.int64), noise_params(planet))
    return (np.diff(np.sign(values), axis=1) != 0).sum(axis=1)


def test_warping_makes_overhangs_and_without_it_every_ray_crosses_once():
    # Gentle terrain: radially it changes slower than the radius, so without warping it is a heightfield.
    hills = replace(BASE, noise=replace(BASE.noise, frequency=1 / 300, amplitude=40.0))
    plain = crossings_along_rays(hills)
    warped = crossings_along_rays(replace(hills, layers=replace(LAYERS, warp=True, warp_frequency=1 / 60,
                                                                 warp_amplitude=80.0)))
    assert (plain == 1).all()
    overhangs = int((warped > 1).sum())
    assert overhangs > 10, overhangs  # rays that leave the ground, cross air under an overhang, re-enter


def test_caves_carve_tunnels_below_the_surface_and_never_break_the_crust():
    from scipy import ndimage

    idx = np.arange(-20, 21)
    x, y = np.meshgrid(idx, idx, indexing="ij")
    z = np.arange(50, 82)  # 200 .. 328 units: from the deepest caves up through the surface
    lattice = np.stack(np.broadcast_arrays(x[..., None], y[..., None], z[None, None, :]), axis=-1)
    solid = density(lattice, noise_params(with_layers()))
    caved = density(lattice, noise_params(with_layers(caves=True)))
    carved = (caved > 0) & (solid < 0)
    labels, caves = ndimage.label(carved)
    assert caves >= 3 and carved.sum() > 200, (caves, carved.sum())
    assert (-solid[carved]).min() > LAYERS.cave_depth_min  # the crust above every cave stays whole
    assert (-solid[carved]).max() < LAYERS.cave_depth_max
    assert not ((density(lattice, noise_params(with_layers(caves=False))) > 0) & (solid < 0)).any()


def elevation(planet, count=20000):
    """Elevation (density = distance from the centre - radius - elevation) at random lattice points."""
    rng = np.random.default_rng(2)
    lattice = rng.integers(-90, 90, size=(count, 3))
    p = lattice * planet.voxel_size
    return np.linalg.norm(p, axis=1) - planet.radius - density(lattice, noise_params(planet))


def test_continents_make_ocean_floors_and_terraces_make_steps():
    plain, sea = elevation(with_layers()), elevation(with_layers(continents=True))
    assert plain.min() >= -1e-3 and (sea < -0.8 * LAYERS.ocean_depth).mean() > 0.1 and (sea > 1).mean() > 0.1
    assert sea.min() >= -LAYERS.ocean_depth - 1e-3
    ridged = elevation(with_layers(ridges=True))
    assert ridged.mean() > plain.mean() + 0.3 * LAYERS.ridge_height
    assert ridged.max() <= with_layers(ridges=True).land_bound
    terraced = elevation(with_layers(terraces=True))
    land = terraced > 0.5
    flat = np.abs(terraced / LAYERS.terrace_step - np.round(terraced / LAYERS.terrace_step)) < 1e-3
    assert flat[land].mean() > 0.6  # most of the land sits exactly on the steps...
    plain_flat = np.abs(plain / LAYERS.terrace_step - np.round(plain / LAYERS.terrace_step)) < 1e-3
    assert plain_flat[plain > 0.5].mean() < 0.05
    assert terraced.max() <= with_layers(terraces=True).land_bound  # ...and the bound still holds


@pytest.mark.parametrize("layers", [ALL, {"caves": True}, {"continents": True, "warp": True}, {"craters": True},
                                    {"craters": True, "crater_depth": 0.5, "crater_rim": 1.0},
                                    {"erosion": True, "ridges": True, "terraces": True}])
@pytest.mark.slow
def test_band_culling_keeps_every_chunk_with_surface(layers):
    planet = with_layers(**layers)
    size = 16 * planet.voxel_size
    for x, y, z, near, far in chunk_boxes(planet):
        in_band = near <= planet.outer_radius and far >= planet.inner_radius
        # Chunks more than a chunk away from the band are skipped: there the density is dominated
        # by the sphere term by construction (and brute force gets slow).
        near_band = near <= planet.outer_radius + size and far >= planet.inner_radius - size
        if not in_band and near_band:
            grid = density_grid((0, x, y, z), planet, skip_steps=None)[1:-1, 1:-1, 1:-1]
            assert grid.min() >= 0 or grid.max() < 0, (x, y, z)  # no surface outside the band


def test_layer_settings_are_validated():
    with pytest.raises(ValueError, match="layers.cave_depth_max"):
        TerrainLayers(cave_depth_min=50, cave_depth_max=40)
    with pytest.raises(ValueError, match="layers.terrace_sharpness"):
        TerrainLayers(terrace_sharpness=0)
    with pytest.raises(ValueError, match="layers.cave_frequency"):
        PlanetSettings(voxel_size=10.0, layers=TerrainLayers(caves=True, cave_frequency=0.1))
    with pytest.raises(ValueError, match="layers.erosion_strength must be >= 0"):
        TerrainLayers(erosion_strength=-1.0)
    with pytest.raises(ValueError, match="layers.erosion_valleys must be in"):
        TerrainLayers(erosion_valleys=1.5)
    with pytest.raises(ValueError, match="layers.crater_frequency must be > 0"):
        TerrainLayers(crater_frequency=0.0)
    for name in ("crater_depth", "crater_rim"):
        with pytest.raises(ValueError, match=f"layers.{name} must be >= 0"):
            TerrainLayers(**{name: -0.1})
    with pytest.raises(ValueError, match="layers.crater_depth must be <= 0.5"):  # deeper bowls would leave the cells
        TerrainLayers(crater_depth=0.6)
    with pytest.raises(ValueError, match="layers.crater_rim must be <= 1"):
        TerrainLayers(crater_rim=1.5)
    with pytest.raises(ValueError, match="layers.crater_seed must be an integer"):
        TerrainLayers(crater_seed=1.5)
    with pytest.raises(ValueError, match="layers.crater_frequency"):  # its small craters would alias
        PlanetSettings(voxel_size=10.0, layers=TerrainLayers(craters=True, crater_frequency=0.03))
    PlanetSettings(voxel_size=10.0, layers=TerrainLayers(craters=False, crater_frequency=0.03))  # off: unchecked


def test_erosion_never_raises_the_bounds_and_craters_are_off_by_default():
    planet = PlanetSettings()
    assert planet.layers.erosion and not planet.layers.craters and planet.layers.crater_reach == (0.0, 0.0)
    plain = replace(planet, layers=replace(planet.layers, erosion=False))
    assert (planet.land_bound, planet.inner_radius) == (plain.land_bound, plain.inner_radius)


# Rolling hills with plains (min_height), as on the default planet, at the test planet's size.
HILLS = replace(BASE, noise=replace(BASE.noise, min_height=0.3, octaves=5, frequency=1 / 150, amplitude=30.0))


def test_erosion_smooths_the_valleys_more_than_the_peaks(gl):
    """erosion_slope_ratio (benchmarks/terrain_stats.py): mean slope of the lowest land quartile over
    that of the highest, on meshes of the same surface chunks; plain fBm's slopes do not depend on height."""
    small = erosion_slope_ratios(replace(HILLS, layers=LAYERS), 120, gl)
    assert small["plain_slope_ratio"] > 0.85 and small["erosion_slope_ratio"] < 0.7, small
    # The default planet: its coasts (the continents' slopes) make the plain terrain's lowlands the
    # steepest; erosion's plains and peaks turn that around.
    default = erosion_slope_ratios(PlanetSettings(), 120, gl)
    assert default["erosion_slope_ratio"] <= 0.6 < default["plain_slope_ratio"], default


def test_erosion_keeps_the_fbm_in_its_range():
    for layers in ({}, {"ridges": True}, {"erosion_strength": 50.0, "erosion_valleys": 1.0},
                   {"continents": True, "erosion_plains": 3.0}):
        planet = replace(HILLS, layers=replace(LAYERS, erosion=True, **layers))
        eroded = elevation(planet)
        floor = planet.layers.ocean_depth if planet.layers.continents else 0.0
        assert eroded.min() >= -floor - 1e-3 and eroded.max() <= planet.land_bound
    # No damping and no fade: bit for bit the terrain without the layer (simplex3_grad's values are simplex3's).
    idle = replace(HILLS, layers=replace(LAYERS, erosion=True, ridges=True, erosion_strength=0.0, erosion_valleys=0.0,
                                         erosion_peaks=0.0, erosion_plains=0.0))
    np.testing.assert_array_equal(elevation(idle), elevation(replace(HILLS, layers=replace(LAYERS, ridges=True))))


@pytest.mark.slow
def test_craters_make_bowls_below_their_rims():
    """The surface with and without craters along many directions: their difference stays within the
    bounds, has bowls nearly as deep as the largest craters allow, the deepest one ringed by a raised
    rim, and undisturbed ground between the craters."""
    flat = replace(BASE, noise=replace(BASE.noise, amplitude=2.0))
    cratered = replace(flat, layers=replace(LAYERS, craters=True))
    rim, depth = cratered.layers.crater_reach
    # The largest field's deepest bowl and highest rim (each finer field's are CRATER_FINE times less).
    large_depth = cratered.layers.crater_depth * CRATER_RADIUS / cratered.layers.crater_frequency
    large_rim = cratered.layers.crater_rim * large_depth

    def dent(dirs):
        return surface_radii(cratered, dirs) - surface_radii(flat, dirs)

    rng = np.random.default_rng(3)
    dirs = rng.normal(size=(8000, 3))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    found = dent(dirs)
    assert found.min() >= -depth - 0.1 and found.max() <= rim + 0.1
    assert (np.abs(found) > 0.5).mean() > 0.2 and (np.abs(found) < 1e-3).mean() > 0.2  # craters, flat between
    deepest = dirs[found.argmin()]
    assert found.min() < -0.8 * large_depth, found.min()
    # Overlapping rims keep the highest: no rim rises much above the largest craters' own.
    assert found.max() < 1.5 * large_rim, found.max()
    # A grid in the tangent plane around the deepest bowl, as far as a large crater's rim reaches.
    east = np.cross(deepest, [0.0, 0.0, 1.0])
    east /= np.linalg.norm(east)
    north = np.cross(deepest, east)
    u = np.linspace(-1, 1, 41) * CRATER_REACH * CRATER_RADIUS / cratered.layers.crater_frequency
    a, b = np.meshgrid(u, u, indexing="ij")
    grid = cratered.radius * deepest + a[..., None] * east + b[..., None] * north
    around = dent((grid / np.linalg.norm(grid, axis=-1, keepdims=True)).reshape(-1, 3)).reshape(41, 41)
    assert around.max() > 0.5 * large_rim and around.max() - around.min() > 0.9 * large_depth, (around.min(),
                                                                                                   around.max())
    # The rim rings the bowl: higher than the bowl's middle all round, on the grid's axes.
    middle = around[17:24, 17:24].min()
    for ray in (around[20, :20], around[20, 21:], around[:20, 20], around[21:, 20]):
        assert ray.max() > middle + 0.9 * large_depth, ray


def test_craters_cover_a_moon():
    """On a moon-like planet (radius 1800, voxel 8, low fBm) with the default crater settings, at least a
    quarter of the surface lies in a bowl or on a rim (dented more than a unit), at every scale: large
    basins (deeper than 20 units) as well as small pits (1 to 5 units)."""
    dent = crater_dents(MOON_TEST, 3000)
    rim, depth = MOON_TEST.layers.crater_reach
    assert dent.min() >= -depth - 0.1 and dent.max() <= rim + 0.1
    assert (np.abs(dent) > 1.0).mean() >= 0.25, (np.abs(dent) > 1.0).mean()
    assert (dent < -20.0).mean() > 0.01 and ((dent < -1.0) & (dent > -5.0)).mean() > 0.05
