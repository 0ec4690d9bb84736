"""Sculpt edits in the generator: the GPU density pass against the numpy reference bit for bit, what an
edit does to the field (solid inside a raise, air inside a dig, the rest untouched), which chunks it
changes, the density cache it invalidates, and closed surfaces across a LOD plan with edits. Pure."""

from dataclasses import replace

import numpy as np
import pytest
from helpers import PLAIN_LAYERS, digest, surface_keys, topology
from voxel_planets.bake import weld_chunks
from voxel_planets.core.chunks import chunk_origin, chunk_step
from voxel_planets.core.edits import NO_EDITS, Edits, chunk_boxes, make_edit, stale_keys, touching
from voxel_planets.core.settings import LodSettings, NoiseSettings, PlanetSettings, TerrainLayers
from voxel_planets.gpu.compute_passes import GPU_SLICE_ROWS
from voxel_planets.gpu.gl_backend import GlBackend
from voxel_planets.gpu.layout import GRID, ROWS
from voxel_planets.gpu.noise_params import SHELL_SKIP_STEPS
from voxel_planets.gpu.reference import ReferenceBackend, density_grid
from voxel_planets.lod import plan, transition_masks

# A 300-unit planet at voxel 4 with gentle hills: level-0 chunks are 64 units, edits of 6-30 units.
PLANET = PlanetSettings(layers=PLAIN_LAYERS, radius=300.0, voxel_size=4.0,
                        noise=NoiseSettings(seed=11, frequency=1 / 120, amplitude=20.0, octaves=4, min_height=0.0))
OPS_SHAPES = [("ADD", "SPHERE"), ("ADD", "BOX"), ("ADD", "CAPSULE"), ("SUBTRACT", "SPHERE"), ("SUBTRACT", "BOX"),
              ("SUBTRACT", "CAPSULE"), ("FLATTEN", "SPHERE")]


def on_surface(direction, height=0.0, planet=PLANET):
    d = np.asarray(direction, dtype=float)
    return d / np.linalg.norm(d) * (planet.radius + height)


def directions(n):
    """n directions spread over the sphere (a Fibonacci spiral)."""
    i = np.arange(n) + 0.5
    z = 1.0 - 2.0 * i / n
    a = np.pi * (1.0 + 5**0.5) * i
    return np.stack([np.sqrt(1 - z * z) * np.cos(a), np.sqrt(1 - z * z) * np.sin(a), z], axis=1)


def stamp(op, shape, centre, radius, strength=1.0, blend=0.0):
    end = None
    if shape == "CAPSULE":  # along the ground, tilted a little
        up = centre / np.linalg.norm(centre)
        side = np.cross(up, [0.3, 0.5, 0.8])
        end = centre + side / np.linalg.norm(side) * 1.5 * radius - up * 0.3 * radius
    return make_edit(op, centre, radius, strength, blend, shape, end)


def with_edits(rows, planet=PLANET):
    return replace(planet, edits=Edits(np.array(rows)))


def band_keys(planet, level):
    """Every chunk of a level whose box meets the surface band."""
    size = planet.voxel_size * (16 << level)
    n = int(np.ceil(planet.outer_radius / size)) + 1
    c = np.arange(-n, n)
    x, y, z = (a.ravel() for a in np.meshgrid(c, c, c, indexing="ij"))
    lo = np.stack([x, y, z], axis=1) * size
    near = np.linalg.norm(np.clip(0.0, lo, lo + size), axis=1)
    far = np.linalg.norm(np.maximum(np.abs(lo), np.abs(lo + size)), axis=1)
    keep = (near <= planet.outer_radius) & (far >= planet.inner_radius)
    return [(level, int(a), int(b), int(c)) for a, b, c in zip(x[keep], y[keep], z[keep])]


def touched_keys(planet, levels=(0, 1)):
    keys = [k for level in levels for k in band_keys(planet, level)]
    return [k for k, t in zip(keys, touching(keys, planet.edits, planet.voxel_size)) if len(t)]


def sample_points(key, planet):
    """Planet-space positions of a chunk's GRID**3 samples [z, y, x, 3] (float64)."""
    idx = np.arange(GRID) - 1
    z, y, x = np.meshgrid(idx, idx, idx, indexing="ij")
    origin = np.array(chunk_origin(key))[None, None, None]
    return (origin + np.stack([x, y, z], axis=-1) * chunk_step(key)) * planet.voxel_size


@pytest.fixture(scope="module")
def small_block():
    """A backend whose uniform block holds two edit records: batches touching more take the storage
    buffer path (EDITS_STORAGE). Its density cache starts empty for the cache test."""
    backend = GlBackend()
    backend._max_uniform_edits = 2  # before the first edit variant compiles: the block's length
    yield backend
    backend.close()


# -- GPU against the reference ------------------------------------------------------------------

EVERY_KIND = [stamp(op, shape, on_surface(d, 5.0 if op == "SUBTRACT" else -3.0), radius, strength, blend)
              for (op, shape), (radius, strength, blend), d in zip(
                  [(o, s) for o, s in OPS_SHAPES for _ in range(4)],
                  [(12.0, 1.0, 0.0), (10.0, 0.5, 0.0), (14.0, 1.0, 6.0), (9.0, 0.5, 4.0)] * len(OPS_SHAPES),
                  directions(4 * len(OPS_SHAPES)))]
OVERLAP = on_surface((0.2, -0.4, 0.9))
OVERLAPPING = [stamp("ADD", "SPHERE", OVERLAP, 18.0, 1.0, 4.0), stamp("SUBTRACT", "BOX", OVERLAP + 6, 10.0, 0.7, 3.0),
               stamp("FLATTEN", "SPHERE", OVERLAP - 4, 16.0, 0.6, 2.0), stamp("SUBTRACT", "CAPSULE", OVERLAP, 5.0),
               stamp("ADD", "BOX", OVERLAP - 8, 7.0, 1.0, 0.0)]
EDITED = with_edits(EVERY_KIND + OVERLAPPING)


def test_gpu_density_with_edits_equals_the_reference_bit_for_bit(gl, small_block):
    keys = touched_keys(EDITED)[::2]
    assert {k[0] for k in keys} == {0, 1} and len(keys) > 60
    grids = gl.density_grids(keys, EDITED)  # the records in a uniform block
    # Two records fit small_block's: its batches take the storage buffer and its index list.
    np.testing.assert_array_equal(small_block.density_grids(keys, EDITED), grids)
    flipped = 0
    for key, grid, unedited in zip(keys, grids, gl.density_grids(keys, PLANET)):
        np.testing.assert_array_equal(grid, density_grid(key, EDITED), err_msg=str(key))
        flipped += int((np.signbit(grid) != np.signbit(unedited)).any())
    assert flipped > 0.3 * len(keys)  # the edits move the surface in many of the chunks they touch


def test_gpu_meshes_with_edits_equal_the_reference(gl):
    keys = touched_keys(with_edits(OVERLAPPING)) + touched_keys(with_edits(EVERY_KIND[::7]), levels=(1,))
    masks = [(i * 37) % 64 for i in range(len(keys))]  # every face pattern, transition cells included
    gpu = gl.generate(keys, EDITED, transitions=masks)
    ref = ReferenceBackend().generate(keys, EDITED, transitions=masks)
    assert sum(m.triangle_count for m in gpu) > 1000
    for g, r in zip(gpu, ref):
        np.testing.assert_array_equal(g.positions, r.positions)
        np.testing.assert_array_equal(g.normals, r.normals)
        np.testing.assert_array_equal(g.triangles, r.triangles)


# -- what an edit does ----------------------------------------------------------------------------

@pytest.mark.parametrize("op", ["ADD", "SUBTRACT"])
def test_a_full_strength_sphere_fills_or_empties_its_inside_and_leaves_the_rest(gl, op):
    centre, radius = on_surface((0.5, 0.7, -0.3), 2.0), 20.0
    planet = with_edits([make_edit(op, centre, radius)])
    keys = touched_keys(planet)
    lo, hi = planet.edits.bounds_for(planet.voxel_size)
    inside_count = changed = skipped = 0
    surface = (slice(1, -1),) * 3  # the field's samples (the apron holds it only where normals read it)
    for key, whole in zip(keys, gl.density_grids(keys, planet)):
        p, grid = sample_points(key, planet)[surface], whole[surface]
        inside = np.linalg.norm(p - centre, axis=-1) < radius - 1e-3
        assert ((grid[inside] < 0) if op == "ADD" else (grid[inside] > 0)).all()
        inside_count += int(inside.sum())
        beyond = ((p < lo[0]) | (p > hi[0])).any(axis=-1)
        unedited = density_grid(key, PLANET, skip_steps=None)[surface]  # the field itself, noise everywhere
        np.testing.assert_array_equal(density_grid(key, planet, skip_steps=None)[surface][beyond], unedited[beyond])
        # The shell skip gives a sample far from the band and from every edit the band's distance.
        kept = density_grid(key, PLANET)[surface]
        m = SHELL_SKIP_STEPS * chunk_step(key) * planet.voxel_size
        far = ((p < lo[0] - m) | (p > hi[0] + m)).any(axis=-1) & (kept != unedited)
        np.testing.assert_array_equal(grid[far], kept[far])
        skipped += int(far.sum())
        changed += int((grid != unedited).sum())
    assert changed > inside_count > 0.9 * 4 / 3 * np.pi * (radius / planet.voxel_size) ** 3 / 1.5
    assert skipped > 0
    assert inside_count > 0.9 * 4 / 3 * np.pi * (radius / planet.voxel_size) ** 3 / 1.5


def test_a_dug_tunnel_goes_through_the_crust(gl):
    """A capsule dug along a chord that enters and leaves above the highest ground: air all along its
    axis, where the planet without it is solid ground for much of the way."""
    top = PLANET.outer_radius + 6.0
    half = np.arccos((PLANET.radius - 15.0) / top)  # the chord's middle 15 below the mean ground
    a, b = (top * np.array([np.cos(s * half), np.sin(s * half), 0.0]) for s in (-1, 1))
    radius = 6.0
    planet = with_edits([make_edit("SUBTRACT", a, radius, shape="CAPSULE", end=b)])
    keys = touched_keys(planet, levels=(0,))
    solid_before = near_axis = 0
    surface = (slice(1, -1),) * 3  # the field's samples (the apron holds it only where normals read it)
    for key, whole in zip(keys, gl.density_grids(keys, planet)):
        p, grid = sample_points(key, planet)[surface], whole[surface]
        t = np.clip(((p - a) @ (b - a)) / np.dot(b - a, b - a), 0.0, 1.0)
        on_axis = np.linalg.norm(p - (a + t[..., None] * (b - a)), axis=-1) < 0.75 * radius
        assert (grid[on_axis] > 0).all(), key
        near_axis += int(on_axis.sum())
        solid_before += int((density_grid(key, PLANET, skip_steps=None)[surface][on_axis] < 0).sum())
    depth = PLANET.radius - np.linalg.norm((a + b) / 2)
    assert depth > 0 and near_axis > 250 and solid_before > 0.3 * near_axis


# -- which chunks change ---------------------------------------------------------------------------

def test_only_the_chunks_an_edit_touches_change(gl):
    viewer = on_surface((0.3, 0.2, 1.0), 30.0)
    keys = sorted(plan(viewer, PLANET, LodSettings(rings=2)))
    assert len({k[0] for k in keys}) > 2
    edits = [make_edit("ADD", on_surface((0.3, 0.2, 1.0), 4.0), 14.0, 1.0, 5.0),
             make_edit("SUBTRACT", on_surface((0.25, 0.3, 1.0)), 10.0, shape="BOX")]
    planet = with_edits(edits)
    before, after = gl.density_grids(keys, PLANET), gl.density_grids(keys, planet)
    changed = {k for k, x, y in zip(keys, before, after) if (x != y).any()}
    stale = stale_keys(keys, NO_EDITS, planet.edits, planet.voxel_size)
    touched = {k for k, t in zip(keys, touching(keys, planet.edits, planet.voxel_size)) if len(t)}
    assert changed and changed <= stale and stale == touched
    # The definition: the chunks whose sample box (apron included) meets an edit's box and comes
    # nearer its centre than the shape's reach (radius, times sqrt 3 for a box) plus the fade.
    lo, hi = planet.edits.bounds_for(planet.voxel_size)
    klo, khi = chunk_boxes(keys, planet.voxel_size)
    reach = [14.0 + 1.25 * 5.0 + 5.0, 10.0 * 3**0.5 + 2 * planet.voxel_size]
    centres = planet.edits.array[:, 2:5]
    meets = {k for k, a, b in zip(keys, klo, khi)
             if any((a <= h).all() and (b >= q).all() and np.linalg.norm(np.clip(c, a, b) - c) < r + 1e-3
                    for q, h, c, r in zip(lo, hi, centres, reach))}
    assert stale == meets
    assert len(stale) < len(keys) / 4


def test_an_edit_recomputes_only_its_chunks_and_the_rest_come_from_the_cache(small_block):
    keys = touched_keys(with_edits([make_edit("ADD", on_surface((0.6, -0.6, 0.5)), 40.0)]), levels=(0,))[:40]
    edited = with_edits([make_edit("SUBTRACT", on_surface((0.6, -0.6, 0.5)), 12.0, 1.0, 3.0)])
    touched = {k for k, t in zip(keys, touching(keys, edited.edits, edited.voxel_size)) if len(t)}
    assert 0 < len(touched) < len(keys)
    small_block.generate(keys, PLANET, batch_chunks=64)
    assert small_block.last.cached == 0
    meshes = small_block.generate(keys, edited, batch_chunks=64)
    assert small_block.last.cached == len(keys) - len(touched)
    small_block.generate(keys, edited, batch_chunks=64)
    assert small_block.last.cached == len(keys)  # the edited grids are cached under their edits
    undone = small_block.generate(keys, PLANET, batch_chunks=64)
    assert small_block.last.cached == len(keys)  # and the unedited ones were kept: undo costs nothing
    cold = GlBackend(density_cache_chunks=0)
    try:
        for a, b in ((meshes, cold.generate(keys, edited)), (undone, cold.generate(keys, PLANET))):
            for m, c in zip(a, b):
                assert m.key == c.key
                np.testing.assert_array_equal(m.positions, c.positions)
                np.testing.assert_array_equal(m.normals, c.normals)
                np.testing.assert_array_equal(m.triangles, c.triangles)
    finally:
        cold.close()


def test_a_new_edit_list_packs_no_new_params():
    from voxel_planets.gpu.block_packing import packed_base_params, packed_params

    packed_params(PLANET)
    hits = packed_base_params.cache_info().hits
    assert packed_params(EDITED) is packed_params(PLANET)
    assert packed_base_params.cache_info().hits == hits + 2


# -- closed surfaces --------------------------------------------------------------------------------

def plan_meshes(gl, planet, viewer, rings=2):
    keys = sorted(plan(viewer, planet, LodSettings(rings=rings)))
    masks = transition_masks(keys)
    return keys, gl.generate(keys, planet, transitions=[masks[k] for k in keys])


def test_a_whole_plan_with_edits_is_closed(gl):
    d = np.array([-0.4, 0.8, 0.3])
    top = PLANET.outer_radius - PLANET.radius  # a knoll to the band's top (the test below goes above it)
    side = np.cross(d, [0, 0, 1.0])
    edits = [make_edit("ADD", on_surface(d, top - 14.0), 12.0, 1.0, 4.0),  # a knoll up to the band's top
             make_edit("SUBTRACT", on_surface(d + 0.05 * side, 2.0), 9.0),
             make_edit("SUBTRACT", on_surface(d - 0.06 * side, 3.0), 5.0, shape="CAPSULE",
                       end=on_surface(d - 0.12 * side, 3.0)),
             make_edit("FLATTEN", on_surface(d + 0.1 * side), 14.0, 0.8, 2.0),
             make_edit("ADD", on_surface(d - 0.05 * side), 8.0, 1.0, 0.0, "BOX")]
    planet = with_edits(edits)
    keys, meshes = plan_meshes(gl, planet, on_surface(d, 20.0))
    assert len({k[0] for k in keys}) > 1
    assert sum(1 for t in touching(keys, planet.edits, planet.voxel_size) if len(t)) >= 3
    welded = weld_chunks(meshes)
    topo = topology(welded.positions, welded.triangles)
    assert topo["boundary_edges"] == 0 and topo["nonmanifold_edges"] == 0


def test_a_raise_above_the_band_is_closed(gl):
    d = np.array([0.7, 0.1, -0.7])
    planet = with_edits([make_edit("ADD", on_surface(d, PLANET.outer_radius - PLANET.radius), 20.0, 1.0, 4.0)])
    keys, meshes = plan_meshes(gl, planet, on_surface(d, 40.0))
    welded = weld_chunks(meshes)
    topo = topology(welded.positions, welded.triangles)
    assert topo["boundary_edges"] == 0 and topo["nonmanifold_edges"] == 0
    top = max(np.linalg.norm(m.planet_positions(), axis=1).max() for m in meshes if m.vertex_count)
    assert top > planet.outer_radius + 10.0


def test_chunks_a_full_strength_edit_wholly_holds_are_skipped_and_truly_empty(gl):
    from voxel_planets.core.edits import covered

    big = with_edits([make_edit("SUBTRACT", on_surface([0, 0, 1]), 120.0, 1.0, 4.0),
                      make_edit("ADD", on_surface([0, 1, 1], 60.0), 90.0),
                      make_edit("ADD", on_surface([1, 0, 0]), 100.0, 0.5)])  # not full strength: never skipped
    keys = sorted(plan(on_surface([0, 0.3, 1], 30.0), big, LodSettings(rings=3)))
    full = covered(keys, big.edits, big.voxel_size)
    assert sum(full) >= 3
    for key, skip in zip(keys, full):
        grid = density_grid(key, big, skip_steps=None)  # the field at every sample, the apron's too
        if skip:
            assert (grid > 0).all() or (grid < 0).all()  # a skipped chunk has one sign at every sample
    masks = transition_masks(keys)
    ours = gl.generate(keys, big, transitions=[masks[k] for k in keys])
    reference = ReferenceBackend().generate(keys, big, transitions=[masks[k] for k in keys])
    assert all(not m.vertex_count for m, skip in zip(ours, full) if skip)
    for a, b in zip(ours, reference):
        assert np.array_equal(a.positions, b.positions) and np.array_equal(a.triangles, b.triangles)
    welded = weld_chunks(ours)
    topo = topology(welded.positions, welded.triangles)
    assert topo["boundary_edges"] == 0 and topo["nonmanifold_edges"] == 0


def test_the_shell_skip_near_edits_changes_no_mesh(gl):
    """Samples beyond the band and far from every edit that can make surface there keep the band's
    distance (a raise makes none below the band, a dig none above it): the meshes are bit-identical
    to evaluating the noise at every sample, and both backends agree."""
    from voxel_planets.gpu.reference_mc import chunk_mesh_arrays
    from voxel_planets.gpu.reference_transvoxel import sibling_faces

    d = np.array([0.2, -0.5, 0.8])
    side = np.cross(d, [1.0, 0, 0])
    planet = with_edits([make_edit("ADD", on_surface(d, PLANET.outer_radius - PLANET.radius + 6.0), 14.0, 1.0, 3.0),
                         make_edit("SUBTRACT", on_surface(d + 0.2 * side, -10.0), 16.0, 1.0, 2.0),
                         make_edit("SUBTRACT", on_surface(d - 0.2 * side, 40.0), 12.0),  # in the air: nothing
                         make_edit("FLATTEN", on_surface(d - 0.1 * side, 3.0), 12.0, 1.0, 2.0)])
    keys = sorted(plan(on_surface(d, 30.0), planet, LodSettings(rings=2)))
    keys = [k for k, t in zip(keys, touching(keys, planet.edits, planet.voxel_size)) if len(t)]
    masks = [(i * 29) % 64 for i in range(len(keys))]
    full = GlBackend(shell_skip_steps=None)
    try:
        exact = full.generate(keys, planet, transitions=masks)
    finally:
        full.close()
    fast = gl.generate(keys, planet, transitions=masks)
    skipped = 0
    for key, mask, a, b in zip(keys, masks, fast, exact):
        np.testing.assert_array_equal(a.positions, b.positions)
        np.testing.assert_array_equal(a.normals, b.normals)
        np.testing.assert_array_equal(a.triangles, b.triangles)
        grid, slow = density_grid(key, planet), density_grid(key, planet, skip_steps=None)
        surface = (slice(1, -1),) * 3  # the apron takes its nearest surface sample's value where unread
        np.testing.assert_array_equal(grid[surface] < 0, slow[surface] < 0)
        skipped += int((grid[surface] != slow[surface]).sum())
        pos, nrm, tri, *_ = chunk_mesh_arrays(slow, planet.voxel_size * chunk_step(key), mask, sibling_faces(key))
        np.testing.assert_array_equal(a.positions, pos)
        np.testing.assert_array_equal(a.triangles, tri)
    assert skipped > 0 and sum(m.triangle_count for m in fast) > 500


def test_cpu_fallback_on_every_core_makes_the_bytes_one_thread_makes_with_edits():
    keys = touched_keys(EDITED)[::3]
    plain = ReferenceBackend(threads=1).generate(keys, EDITED)
    assert digest(ReferenceBackend(threads=3).generate(keys, EDITED)) == digest(plain)
    assert sum(m.triangle_count for m in plain) > 0


@pytest.mark.parametrize("slice_rows", [GPU_SLICE_ROWS, 100, ROWS])
def test_every_slicing_of_the_density_pass_gives_the_same_bits(gl, slice_rows):
    """density.comp lists the samples that need the noise per work group of `slice_rows` sample rows
    (a GPU gets many small groups, a CPU driver a few large ones; 100 leaves a part slice at the end):
    each sample's value is the same whichever group computes it, in every layer and near edits."""
    terrain = replace(PLANET, layers=TerrainLayers(warp=True, terraces=True, caves=True, craters=True))
    sliced = GlBackend(slice_rows=slice_rows)
    try:
        for planet, keys in ((EDITED, touched_keys(EDITED)[::3]), (terrain, surface_keys(terrain, 0, 24))):
            np.testing.assert_array_equal(sliced.density_grids(keys, planet), gl.density_grids(keys, planet))
            assert digest(sliced.generate(keys, planet)) == digest(gl.generate(keys, planet))
        edited = touched_keys(EDITED)[::3]
        for key, grid in zip(edited, sliced.density_grids(edited, EDITED)):
            np.testing.assert_array_equal(grid, density_grid(key, EDITED), err_msg=str(key))
    finally:
        sliced.close()


# -- roughness ----------------------------------------------------------------------------------------

ROUGH = [make_edit(op, on_surface(d, 5.0 if op == "SUBTRACT" else -3.0), 14.0, 1.0, 3.0, shape,
                   on_surface(d + 0.03, 2.0) if shape == "CAPSULE" else None, roughness=0.8)
         for (op, shape), d in zip(OPS_SHAPES, directions(len(OPS_SHAPES)) * -1.0)]


def test_rough_edits_on_the_gpu_equal_the_reference_bit_for_bit(gl, small_block):
    planet = with_edits(ROUGH)
    keys = touched_keys(planet)
    assert len(keys) > 30
    grids = gl.density_grids(keys, planet)
    np.testing.assert_array_equal(small_block.density_grids(keys, planet), grids)
    smooth = gl.density_grids(keys, with_edits([np.append(r[:-1], 0.0) for r in ROUGH]))
    for key, grid in zip(keys, grids):
        np.testing.assert_array_equal(grid, density_grid(key, planet), err_msg=str(key))
    assert sum(int((np.signbit(g) != np.signbit(s)).any()) for g, s in zip(grids, smooth)) > 0.3 * len(keys)


def test_a_rough_raise_is_a_hill_with_relief_and_stays_in_its_box(gl):
    """The rough raise's top is uneven (its surface's height above the centre varies by much of a
    voxel), a smooth one's follows the sphere; every change stays inside the edit's box."""
    up = np.array([0.5, -0.5, 0.7]) / np.linalg.norm([0.5, -0.5, 0.7])
    centre = on_surface(up, -6.0)
    heights = {}
    for roughness in (0.0, 1.0):
        planet = with_edits([make_edit("ADD", centre, 24.0, 1.0, 2.0, roughness=roughness)])
        keys = touched_keys(planet, levels=(0,))
        meshes = gl.generate(keys, planet)
        points = np.concatenate([m.positions.astype(np.float64) + np.array(chunk_origin(m.key)) * planet.voxel_size
                                 for m in meshes if m.triangle_count])
        rel = points - centre
        along = rel @ up
        across = np.linalg.norm(rel - np.outer(along, up), axis=1)
        crown = (across < 12.0) & (along > 0.0)  # the stamp's top, half its radius across
        sphere = np.sqrt(np.maximum(24.0**2 - across[crown] ** 2, 0.0))
        heights[roughness] = along[crown] - sphere  # 0 on the smooth ball
        lo, hi = planet.edits.bounds_for(planet.voxel_size)
        everywhere = band_keys(planet, 0)
        outside = [k for k, t in zip(everywhere, touching(everywhere, planet.edits, planet.voxel_size)) if not len(t)]
        near = [k for k in outside if np.linalg.norm(np.array(chunk_origin(k)) * planet.voxel_size - centre) < 150.0]
        for key, a, b in zip(near, gl.density_grids(near, planet), gl.density_grids(near, PLANET)):
            np.testing.assert_array_equal(a, b, err_msg=str(key))  # untouched outside its box
    assert np.abs(heights[0.0]).max() < 1.0
    assert heights[1.0].std() > 1.5 and np.ptp(heights[1.0]) > 6.0  # metres of relief on a 24 m hill


def test_a_whole_plan_with_rough_edits_is_closed(gl):
    d = np.array([0.2, -0.9, 0.35])
    side = np.cross(d, [0, 0, 1.0])
    edits = [make_edit("ADD", on_surface(d), 16.0, 1.0, 3.0, roughness=1.0),
             make_edit("SUBTRACT", on_surface(d + 0.06 * side, 4.0), 12.0, 1.0, 2.0, roughness=0.7),
             make_edit("ADD", on_surface(d - 0.06 * side), 9.0, 1.0, 0.0, "BOX", roughness=0.5)]
    planet = with_edits(edits)
    keys, meshes = plan_meshes(gl, planet, on_surface(d, 20.0))
    assert sum(1 for t in touching(keys, planet.edits, planet.voxel_size) if len(t)) >= 3
    welded = weld_chunks(meshes)
    topo = topology(welded.positions, welded.triangles)
    assert topo["boundary_edges"] == 0 and topo["nonmanifold_edges"] == 0


def test_roughness_out_of_range_is_refused_by_its_label():
    with pytest.raises(ValueError, match="Stamp roughness must be in"):
        make_edit("ADD", (0.0, 0.0, 300.0), 10.0, roughness=1.5)
