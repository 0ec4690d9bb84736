"""The chunk generator: GPU against the numpy reference, seams, closed surfaces, determinism, limits,
the CPU fallback's groups. The generator thread is in test_generator_worker.py."""

import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from helpers import NOISY, PLAIN_LAYERS, area_volume, digest, join, surface_keys, topology
from voxel_planets.core.chunks import chunk_step
from voxel_planets.core.settings import NoiseSettings, PlanetSettings
from voxel_planets.gpu import GeneratorSettings, generate_chunks
from voxel_planets.gpu.gl_backend import GlBackend
from voxel_planets.gpu.layout import CELLS
from voxel_planets.gpu.reference import ReferenceBackend, density_grid
from voxel_planets.gpu.reference_mc import mesh_from_grid

ROOT = Path(__file__).resolve().parent.parent


def test_gpu_density_and_meshes_match_reference(gl):
    keys = surface_keys(NOISY, 0, 40) + surface_keys(NOISY, 1, 12) + surface_keys(NOISY, 3)
    grids = gl.density_grids(keys, NOISY)
    for key, grid in zip(keys, grids):
        assert np.abs(grid - density_grid(key, NOISY)).max() <= 1e-4 * NOISY.noise.amplitude
    gpu = gl.generate(keys, NOISY)
    ref = ReferenceBackend().generate(keys, NOISY)
    assert sum(m.triangle_count for m in gpu) > 1000
    for g, r in zip(gpu, ref):
        assert g.key == r.key and g.triangle_count == r.triangle_count
        np.testing.assert_array_equal(g.triangles, r.triangles)
        step = NOISY.voxel_size * chunk_step(g.key)
        if g.vertex_count:
            assert np.abs(g.positions - r.positions).max() <= 1e-4 * step
            assert np.abs(g.normals - r.normals).max() <= 1e-4


@pytest.mark.parametrize("voxel_size", [0.37, 1.0, 8.0, 1000.0])
@pytest.mark.parametrize("axis", [0, 1, 2])
def test_shared_face_vertices_and_normals_are_bitwise_equal(gl, voxel_size, axis):
    scale = voxel_size / 4.0
    planet = PlanetSettings(layers=PLAIN_LAYERS, radius=300.0 * scale, voxel_size=voxel_size,
                            noise=NoiseSettings(seed=3, frequency=1 / (90 * scale), amplitude=40.0 * scale,
                                                                min_height=0.0))
    a = (0, *[0 if i != axis else -1 for i in range(3)])
    candidates = [k for k in surface_keys(planet) if k[1 + axis] == -1]
    a = max(candidates, key=lambda k: len(gl.generate([k], planet)[0].positions))
    b = (0, *[c + (1 if i == axis else 0) for i, c in enumerate(a[1:])])
    ma, mb = gl.generate([a, b], planet)
    face = np.float32(CELLS * voxel_size)  # 16 * float32(step) is exact: power-of-two multiple
    on_a = ma.positions[:, axis] == face
    on_b = mb.positions[:, axis] == 0
    assert on_a.sum() > 10 and on_a.sum() == on_b.sum()
    others = [i for i in range(3) if i != axis]

    def ordered(mesh, mask):
        p, n = mesh.positions[mask], mesh.normals[mask]
        order = np.lexsort(p[:, others].T)
        return p[order][:, others], n[order]

    pa, na = ordered(ma, on_a)
    pb, nb = ordered(mb, on_b)
    assert pa.tobytes() == pb.tobytes()
    assert na.tobytes() == nb.tobytes()


@pytest.mark.parametrize("backend", ["gpu", "cpu"])
def test_no_noise_sphere_across_chunks_is_closed(gl, backend):
    r = 100.0
    planet = PlanetSettings(layers=PLAIN_LAYERS, radius=r, voxel_size=3.0,
                            noise=NoiseSettings(frequency=1 / 2000, amplitude=0.0, min_height=0.0))
    keys = [(0, x, y, z) for x in range(-3, 3) for y in range(-3, 3) for z in range(-3, 3)]
    meshes = gl.generate(keys, planet) if backend == "gpu" else ReferenceBackend().generate(keys, planet)
    vertices, normals, triangles, raw = join(meshes)
    topo = topology(vertices, triangles)
    assert topo == {"euler": 2, "boundary_edges": 0, "nonmanifold_edges": 0}
    area, volume = area_volume(vertices, triangles)
    assert abs(area / (4 * np.pi * r**2) - 1) < 0.01
    assert abs(volume / (4 / 3 * np.pi * r**3) - 1) < 0.01  # positive: triangles wind outward
    assert (np.einsum("ij,ij->i", normals, raw) > 0).all()


def test_marching_cubes_matches_scikit_image():
    skimage = pytest.importorskip("skimage.measure")
    idx = np.arange(19, dtype=np.float64) - 1
    z, y, x = np.meshgrid(idx, idx, idx, indexing="ij")
    # An off-centre ellipsoid: smooth, so no face is ambiguous and every correct MC agrees on topology.
    grid = (np.sqrt(((x - 8.3) / 7.1) ** 2 + ((y - 7.6) / 6.2) ** 2 + ((z - 8.9) / 5.4) ** 2) - 1.0) * 6
    grid = grid.astype(np.float32)
    verts, faces, _, _ = skimage.marching_cubes(grid[1:-1, 1:-1, 1:-1], level=0.0, method="lorensen")
    theirs = skimage.mesh_surface_area(verts, faces)
    # The plain mesher interpolates as scikit-image does; well-shaped triangles keep crossings 7/64
    # of an edge from its ends, for at most half a percent more area.
    for well_shaped, tolerance in ((False, 1e-3), (True, 5e-3)):
        pos, _, tri = mesh_from_grid(grid, 1.0, well_shaped)
        assert len(tri) == len(faces)
        ours, _ = area_volume(pos.astype(np.float64), tri.astype(np.int64))
        assert abs(ours / theirs - 1) < tolerance


@pytest.mark.subprocess
def test_output_is_deterministic_in_and_across_processes(gl):
    keys = surface_keys(NOISY, 0, 30)
    first = digest(gl.generate(keys, NOISY))
    assert digest(gl.generate(keys, NOISY)) == first
    code = (
        f"import sys; sys.path[:0] = [{str(ROOT)!r}, {str(ROOT / 'tests')!r}];"
        "from tools import repo_package; repo_package.load();"
        "from helpers import NOISY, digest, surface_keys;"
        "from voxel_planets.gpu.gl_backend import GlBackend;"
        "print(digest(GlBackend().generate(surface_keys(NOISY, 0, 30), NOISY)))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, check=True)
    assert out.stdout.split()[-1] == first


def test_overflowing_output_is_grown_and_rerun_not_truncated(gl):
    keys = surface_keys(NOISY, 0, 20)
    tiny = GlBackend(vertices_per_chunk=4, triangles_per_chunk=4)
    try:
        meshes = tiny.generate(keys, NOISY)
        assert tiny.last.reruns >= 1
    finally:
        tiny.close()
    assert digest(meshes) == digest(gl.generate(keys, NOISY))


def test_density_cache_reuses_grids_and_never_changes_the_output():
    keys = surface_keys(NOISY, 0, 24)
    uncached = GlBackend(density_cache_chunks=0)
    small = GlBackend(density_cache_chunks=10)
    try:
        plain = digest(uncached.generate(keys, NOISY, batch_chunks=8))
        assert digest(small.generate(keys, NOISY, batch_chunks=8)) == plain
        assert small.last.cached == 0
        # The last ten are cached; a batch mixing them with evicted ones comes out in the callers' order.
        mixed = keys[20:] + keys[:4] + keys[14:20]
        meshes = small.generate(mixed, NOISY, batch_chunks=14)
        assert small.last.cached == 10 and [m.key for m in meshes] == mixed
        assert digest(meshes) == digest(uncached.generate(mixed, NOISY, batch_chunks=14))
        # Other settings: nothing cached may be used.
        other = replace(NOISY, noise=replace(NOISY.noise, seed=8))
        assert digest(small.generate(keys[20:], other)) == digest(uncached.generate(keys[20:], other))
        assert small.last.cached == 0
        # ... and the first settings' grids are still there beside them (two planets share a worker).
        assert digest(small.generate(keys[:4], NOISY)) == digest(uncached.generate(keys[:4], NOISY))
        assert small.last.cached == 4
    finally:
        uncached.close()
        small.close()


def test_earth_radius_at_one_metre_voxels_has_no_float32_jitter(gl):
    earth = PlanetSettings(layers=PLAIN_LAYERS, radius=6_371_000.0, voxel_size=1.0,
                           noise=NoiseSettings(frequency=1 / 2000, amplitude=0.0, min_height=0.0))
    # A chunk on the surface, 45 degrees up from the x axis.
    s = 6_371_000.0 / np.sqrt(2) / CELLS
    key = (0, int(s), 0, int(s))
    meshes = gl.generate([key, (0, int(s), 0, int(s) - 1), (0, int(s) - 1, 0, int(s))], earth)
    p = np.concatenate([m.planet_positions() for m in meshes])
    assert len(p) > 100
    radial_error = np.abs(np.linalg.norm(p, axis=1) - earth.radius)
    assert radial_error.max() < 1e-3  # metres; float32 planet-space coordinates would be off by ~0.5 m
    ref = ReferenceBackend().generate([key], earth)[0]
    assert np.abs(ref.positions - meshes[0].positions).max() <= 1e-4


@pytest.mark.parametrize(
    "make, field",
    [
        (lambda: PlanetSettings(layers=PLAIN_LAYERS, radius=0.0), "planet.radius"),
        (lambda: PlanetSettings(layers=PLAIN_LAYERS, radius=-5.0), "planet.radius"),
        (lambda: PlanetSettings(layers=PLAIN_LAYERS, voxel_size=0.0), "planet.voxel_size"),
        (lambda: PlanetSettings(layers=PLAIN_LAYERS, radius=float("nan")), "planet.radius"),
        (lambda: PlanetSettings(layers=PLAIN_LAYERS, voxel_size=float("inf")), "planet.voxel_size"),
        (lambda: NoiseSettings(octaves=0), "noise.octaves"),
        (lambda: NoiseSettings(octaves=17), "noise.octaves"),
        (lambda: NoiseSettings(amplitude=float("nan")), "noise.amplitude"),
        (lambda: NoiseSettings(frequency=-1.0), "noise.frequency"),
        (lambda: PlanetSettings(layers=PLAIN_LAYERS, radius=1e9, voxel_size=0.1), "planet.voxel_size"),
        (lambda: GeneratorSettings(batch_chunks=1024, memory_cap_mb=16), "generator.batch_chunks"),
        (lambda: GeneratorSettings(batch_chunks=0), "generator.batch_chunks"),
    ],
)
def test_invalid_settings_raise_value_error_naming_the_field(make, field):
    with pytest.raises(ValueError, match=field.replace(".", r"\.")):
        make()


@pytest.mark.parametrize("bad", [(0, 1, 2), (31, 0, 0, 0), (-1, 0, 0, 0), (0, 1.5, 2, 3), (0, np.int64(1), 2, 3),
                                 [0, 1, 2, 3], "0123"])
def test_bad_keys_raise_value_error(bad):
    with pytest.raises(ValueError, match=r"\(level, x, y, z\) tuples of ints with level 0\.\.30"):
        generate_chunks([(0, 1, 2, 3), bad], NOISY)


@pytest.mark.parametrize("chunks, threads, size", [(64, 2, 32), (128, 2, 32), (64, 8, 16), (40, 2, 20), (7, 2, 16),
                                                   (1000, 1, 32)])
def test_cpu_fallback_groups_are_long_and_leave_every_thread_a_group(chunks, threads, size):
    from voxel_planets.gpu.reference import GROUP_CHUNKS, MIN_GROUP_CHUNKS, group_chunks

    assert group_chunks(chunks, threads) == size
    assert MIN_GROUP_CHUNKS <= size <= GROUP_CHUNKS
    groups = -(-chunks // size)
    assert groups >= min(threads, -(-chunks // MIN_GROUP_CHUNKS))  # no thread idle that a group could keep busy


def test_cpu_fallback_on_every_core_makes_the_bytes_one_thread_makes():
    from helpers import CAVES, generate, viewer_at
    from voxel_planets.core.settings import LodSettings
    from voxel_planets.gpu.reference import GROUP_CHUNKS, density_grids
    from voxel_planets.gpu.reference_mc import chunk_mesh_arrays, group_mesh_arrays
    from voxel_planets.lod import plan

    keys = sorted(plan(viewer_at((0.3, 0.2, 1.0), 30.0, CAVES), CAVES, LodSettings(rings=1)))[:5 * GROUP_CHUNKS + 3]
    one, four = ReferenceBackend(threads=1), ReferenceBackend(threads=4)
    plain, threaded = generate(one, keys, CAVES), generate(four, keys, CAVES)  # with transition cells
    assert sum(m.coarse_vertices for m in plain) > 0 and sum(m.triangle_count for m in plain) > 1000
    assert digest(threaded) == digest(plain)
    # A group's samples in one evaluation are each chunk's own, and so are its meshes, made at once.
    group = density_grids(keys[:GROUP_CHUNKS], CAVES)
    for key, grid in zip(keys, group):
        np.testing.assert_array_equal(grid, density_grids([key], CAVES)[0])
    for well_shaped in (True, False):
        steps = [CAVES.voxel_size * chunk_step(k) for k in keys[:GROUP_CHUNKS]]
        together = group_mesh_arrays(group, steps, well_shaped)
        assert sum(len(t) for _, _, t in together) > 100
        for grid, step, arrays in zip(group, steps, together):
            alone = chunk_mesh_arrays(grid, step, well_shaped=well_shaped)[:3]
            for a, b in zip(arrays, alone):
                assert a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()
    with pytest.raises(ValueError, match="threads"):
        ReferenceBackend(threads=-1)
