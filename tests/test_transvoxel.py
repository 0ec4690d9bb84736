"""Crack-free LOD: Transvoxel transition cells where chunks of two sizes meet.

The whole-plan checks weld every chunk of a plan into one mesh and ask for a closed 2-manifold; the
others pin down the parts: the derived tables, the masks from the plan, the coarse vertices, the
secondary positions, GPU against reference, and the streamer rebuilding a chunk when a neighbour's
level changes.
"""

import re
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from helpers import (
    CAVES,
    NOISY,
    assert_closed_plan,
    generate,
    topology,
    viewer_at,
)
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from voxel_planets.bake import weld_chunks
from voxel_planets.core.chunks import chunk_size, chunk_step
from voxel_planets.core.settings import LodSettings
from voxel_planets.gpu import transvoxel_tables as tv
from voxel_planets.gpu.layout import CELLS
from voxel_planets.gpu.reference import ReferenceBackend
from voxel_planets.lod import face_bit, plan, transition_masks
from voxel_planets.schedule.stream import PlanetStream

ROOT = Path(__file__).resolve().parent.parent


directions = st.tuples(*[st.floats(-1, 1) for _ in range(3)]).filter(lambda d: np.linalg.norm(d) > 0.2)


# -- tables -------------------------------------------------------------------------------------

def test_transition_tables_close_every_case_and_match_the_shader():
    for case in range(512):
        tris = tv.TRANSITION_TABLE[case, : 3 * tv.TRANSITION_COUNT[case]].reshape(-1, 3)
        assert (tv.TRANSITION_TABLE[case, 3 * tv.TRANSITION_COUNT[case]:] == -1).all()
        # Inside the cell each edge is shared by two triangles wound opposite ways; the open ones are
        # the segments on the cell's faces, where the neighbouring cell carries the surface on.
        directed = [e for a, b, c in tris.tolist() for e in ((a, b), (b, c), (c, a))]
        assert len(set(directed)) == len(directed), case
        for a, b in directed:
            assert (b, a) in directed or tv.EDGE_FACES[a] & tv.EDGE_FACES[b], (case, a, b)
    assert tv.TRANSITION_COUNT[0] == tv.TRANSITION_COUNT[511] == 0
    assert tv.TRANSITION_COUNT.max() <= tv.MAX_TRIANGLES
    text = (ROOT / "gpu/shaders/transitions.glsl").read_text()
    glsl = [tuple(map(int, m)) for m in re.findall(r"ivec4\((\d), (\d), (\d), (\d)\)", text)]
    python = [(*tv.TEDGE_START[e], tv.TEDGE_AXIS[e], tv.TEDGE_LENGTH[e]) for e in range(16)]
    assert glsl == python


def test_the_shipped_triangle_tables_are_what_the_derivations_make():
    """The extension ships both triangle tables (gpu/derived_tables.py) so no session pays half a
    second deriving them; they must be exactly what tools/derive_tables.py writes from the code now."""
    from voxel_planets.gpu import mc_tables as mc

    from tools import derive_tables

    for (table, counts), derived in (((mc.TRI_TABLE, mc.TRI_COUNT), mc.derive()),
                                     ((tv.TRANSITION_TABLE, tv.TRANSITION_COUNT), tv.derive())):
        np.testing.assert_array_equal(table, derived[0])
        np.testing.assert_array_equal(counts, derived[1])
        assert table.dtype == derived[0].dtype and not table.flags.writeable
    assert derive_tables.OUT.read_text() == derive_tables.source()


# -- masks --------------------------------------------------------------------------------------

@pytest.mark.slow
@settings(max_examples=25, deadline=None)
@given(direction=directions, altitude=st.floats(-30, 600), rings=st.integers(1, 3))
def test_masks_mark_exactly_the_faces_that_touch_a_coarser_chunk(direction, altitude, rings):
    keys = plan(viewer_at(direction, altitude, NOISY), NOISY, LodSettings(rings=rings))
    masks = transition_masks(keys)
    boxes = {k: (np.array(k[1:]) * chunk_size(k), np.array(k[1:]) * chunk_size(k) + chunk_size(k)) for k in keys}
    for key, mask in masks.items():
        lo, hi = boxes[key]
        for axis in range(3):
            for side in (0, 1):
                # Brute force: the point just outside the face's centre, in whichever chunk holds it.
                probe = (lo + hi) / 2.0
                probe[axis] = hi[axis] + 0.5 if side else lo[axis] - 0.5
                holders = [k for k, (a, b) in boxes.items() if (probe >= a).all() and (probe < b).all()]
                coarser = bool(holders) and holders[0][0] > key[0]
                assert bool(mask & face_bit(axis, side)) == coarser
                if holders:
                    assert abs(holders[0][0] - key[0]) <= 1  # 2:1: one level is all a cell spans


# -- the whole planet ---------------------------------------------------------------------------

@pytest.mark.slow
@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(direction=directions, altitude=st.floats(-20, 400), rings=st.integers(1, 3), caves=st.booleans())
def test_whole_plan_is_closed_and_two_manifold(gl, direction, altitude, rings, caves):
    planet = CAVES if caves else NOISY
    keys = plan(viewer_at(direction, altitude, planet), planet, LodSettings(rings=rings))
    meshes = generate(gl, keys, planet)
    assert len({k[0] for k in keys}) > 1
    assert_closed_plan(meshes, planet)


def test_without_transition_cells_the_same_plan_has_cracks(gl):
    keys = plan(viewer_at((0.3, 0.2, 1.0), 30.0, NOISY), NOISY, LodSettings(rings=2))
    before = weld_chunks(generate(gl, keys, NOISY, transitions=False))
    after = weld_chunks(generate(gl, keys, NOISY))
    assert topology(before.positions, before.triangles)["boundary_edges"] > 100
    assert topology(after.positions, after.triangles)["boundary_edges"] == 0


def fine_and_coarse_neighbours(planet):
    """A level-0 chunk with surface whose -x face meets a level-1 chunk, from a real plan."""
    keys = plan(viewer_at((0.3, 0.2, 1.0), 30.0, planet), planet, LodSettings(rings=2))
    masks = transition_masks(keys)
    for k in sorted(keys):
        if k[0] == 0 and masks[k] & face_bit(0, 0):
            coarse = (1, (k[1] - 1) >> 1, k[2] >> 1, k[3] >> 1)
            yield k, masks[k], coarse


def test_coarse_vertices_are_the_coarse_neighbours_and_no_t_junctions(gl):
    checked = 0
    for fine_key, mask, coarse_key in fine_and_coarse_neighbours(NOISY):
        fine, coarse = gl.generate([fine_key, coarse_key], NOISY, transitions=[mask, 0])
        face_x = fine.origin[0]
        fp, cp = fine.planet_positions(), coarse.planet_positions()
        on_face_f = np.abs(fp[:, 0] - face_x) < 1e-9 * NOISY.radius + 1e-7
        on_face_c = np.abs(cp[:, 0] - face_x) < 1e-9 * NOISY.radius + 1e-7
        lo, hi = fine.origin, fine.origin + chunk_size(fine.key) * NOISY.voxel_size
        inside = ((cp[:, 1:] >= lo[1:]) & (cp[:, 1:] <= hi[1:])).all(axis=1)
        shared_c = cp[on_face_c & inside]
        if not len(shared_c):
            continue
        coarse_rows = np.arange(fine.vertex_count) >= fine.vertex_count - fine.coarse_vertices
        face_f = fp[on_face_f & coarse_rows]
        # The fine chunk's coarse vertices are the coarse chunk's vertices on the shared face, all of them.
        d_fc = np.linalg.norm(face_f[:, None] - shared_c[None], axis=2).min(axis=1)
        d_cf = np.linalg.norm(shared_c[:, None] - face_f[None], axis=2).min(axis=1)
        assert d_fc.max() < 1e-6 * NOISY.radius and d_cf.max() < 1e-6 * NOISY.radius
        # No T-junctions: the fine lattice's vertices have left the face (secondary positions), except on
        # the face's rim, where they lie on another face of the chunk and on no coarse edge.
        local = fine.positions / (NOISY.voxel_size * chunk_step(fine.key))
        rim = ((np.abs(local[:, 1:]) < 1e-6) | (np.abs(local[:, 1:] - CELLS) < 1e-6)).any(axis=1)
        assert not (on_face_f & ~coarse_rows & ~rim).any()
        checked += 1
        if checked >= 3:
            break
    assert checked


def test_secondary_positions_give_the_transition_cells_their_own_room(gl):
    fine_key, _, _ = next(fine_and_coarse_neighbours(NOISY))
    plain, = gl.generate([fine_key], NOISY)
    shifted, = gl.generate([fine_key], NOISY, transitions=[face_bit(0, 0)])  # the -x face alone
    step = NOISY.voxel_size * chunk_step(fine_key)
    n_regular = shifted.vertex_count - shifted.coarse_vertices
    assert n_regular == plain.vertex_count and shifted.coarse_vertices > 0
    before, after = plain.positions / step, shifted.positions[:n_regular] / step
    normals = plain.normals
    interior = ((before[:, 1:] >= 1) & (before[:, 1:] <= CELLS - 1)).all(axis=1)  # away from other faces
    on_face = interior & (before[:, 0] == 0)
    # Vertices on the transition face move in by the transition width, less what the tangent-plane
    # projection takes back (Lengyel: (I - n n^T) delta), so the face's cells get a slab of their own.
    expected = 0.5 * (1 - normals[on_face, 0] ** 2)
    assert on_face.sum() > 3
    np.testing.assert_allclose(after[on_face, 0], expected, atol=1e-4)
    # Beyond one cell from the face nothing moves; nothing leaves the chunk.
    far = before[:, 0] >= 1
    np.testing.assert_array_equal(after[far], before[far])
    assert (after >= 0).all() and (after <= CELLS).all()
    # The coarse vertices stay on the face itself, where the coarse neighbour has them.
    assert np.abs(shifted.positions[n_regular:, 0]).max() == 0


@pytest.mark.parametrize("planet", [CAVES, replace(CAVES, well_shaped_triangles=False)],
                         ids=["well-shaped", "plain"])
def test_gpu_matches_reference_with_transition_cells(gl, planet):
    keys = sorted(plan(viewer_at((-0.5, 0.6, 0.4), 20.0, planet), planet, LodSettings(rings=1)))
    masks = transition_masks(keys)
    chosen = [k for k in keys if masks[k]][:24] + [k for k in keys if not masks[k]][:4]
    transitions = [masks[k] for k in chosen]
    gpu = gl.generate(chosen, planet, transitions=transitions)
    ref = ReferenceBackend().generate(chosen, planet, transitions=transitions)
    assert sum(m.coarse_vertices for m in gpu) > 0
    for g, r in zip(gpu, ref):
        assert (g.transitions, g.coarse_vertices) == (r.transitions, r.coarse_vertices)
        np.testing.assert_array_equal(g.triangles, r.triangles)
        step = planet.voxel_size * chunk_step(g.key)
        np.testing.assert_allclose(g.positions / step, r.positions / step, atol=1e-4)
        np.testing.assert_allclose(g.normals, r.normals, atol=1e-3)


def test_bad_transition_masks_raise_value_error(gl):
    key = (0, 0, 0, 4)
    for bad in (64, 1 << 24, -1):  # agreement bits without a transition face; beyond the mask
        with pytest.raises(ValueError, match="six face bits"):
            gl.generate([key], NOISY, transitions=[bad])
    with pytest.raises(ValueError, match="masks for"):
        ReferenceBackend().generate([key], NOISY, transitions=[0, 0])


# -- streaming ----------------------------------------------------------------------------------

def test_streamer_rebuilds_a_chunk_when_a_neighbours_level_changes(gl):
    lod = LodSettings(rings=1, hysteresis=0.0)
    stream = PlanetStream("transvoxel")
    first = viewer_at((0.1, 0.2, 1.0), 40.0, NOISY)
    plan_a = plan(first, NOISY, lod)

    def run(plan_now, viewer):
        todo = stream.begin(plan_now, NOISY, viewer)
        stream.arrive(gl.generate(todo, NOISY, transitions=stream.transitions_for(todo)))
        stream.drop_ready()
        return todo

    run(plan_a, first)
    masks_a = transition_masks(plan_a)
    # Move until a chunk that stays in the plan sees a neighbour change level.
    for shift in np.linspace(40, 400, 19):
        viewer = (first[0] + shift, first[1], first[2])
        plan_b = plan(viewer, NOISY, lod)
        masks_b = transition_masks(plan_b)
        changed = {k for k in plan_a & plan_b if masks_a[k] != masks_b[k]}
        if changed:
            break
    assert changed
    empty = {k for k in plan_a if not stream.chunks[k].vertex_count}  # stay empty whatever their faces
    todo = run(plan_b, viewer)
    assert changed - empty and changed - empty <= set(todo)  # rebuilt, though they stayed in the plan
    assert not (changed & empty & set(todo))
    assert stream.complete and set(stream.chunks) == plan_b
    assert all(stream.chunks[k].transitions == masks_b[k] or not stream.chunks[k].vertex_count for k in plan_b)
    welded = weld_chunks(list(stream.chunks.values()))
    assert topology(welded.positions, welded.triangles)["boundary_edges"] == 0
    # Switching the cells off rebuilds the chunks that had them, with plain faces.
    todo = stream.begin(plan_b, NOISY, viewer, transition_cells=False)
    assert set(todo) == {k for k in plan_b if masks_b[k] and stream.chunks[k].vertex_count}


# -- in Blender -----------------------------------------------------------------------------------

@pytest.mark.render
def test_render_across_a_lod_boundary_shows_no_background_through_the_surface(installed, tmp_path):
    import sys

    sys.path.insert(0, str(ROOT))
    from tools.render_seams import render_seam

    cracked = render_seam(tmp_path / "off.png", transition_cells=False, width=256, samples=2)
    sealed = render_seam(tmp_path / "on.png", transition_cells=True, width=256, samples=2)
    assert cracked > 0.0005  # the view does straddle a boundary: without the cells it shows cracks
    assert sealed == 0.0


def test_refresh_after_a_camera_move_leaves_no_crack_in_the_scene(scene, installed, bpy_session):
    from helpers import chunk_objects, ext, make_camera, make_planet

    bpy = bpy_session
    obj = make_planet(bpy, voxel_size=4.0, rings=1, amplitude=40.0, frequency=1 / 90, octaves=5)
    cam = make_camera(bpy, (20.0, -85.0, 370.0))
    bpy.ops.planet.refresh()
    stream = ext(installed, "schedule.stream").existing_stream(obj.planet.uid)
    before = transition_masks(stream.plan)
    cam.location = (150.0, 60.0, 340.0)
    bpy.context.view_layer.update()
    bpy.ops.planet.refresh()
    after = transition_masks(stream.plan)
    assert {k for k in set(before) & set(after) if before[k] != after[k]}  # neighbours changed level
    assert all(stream.chunks[k].transitions == after[k] or not stream.chunks[k].vertex_count for k in stream.plan)
    shown = sum(len(o.data.polygons) for o in chunk_objects(bpy, obj))
    assert shown == stream.triangles
    welded = weld_chunks(list(stream.chunks.values()))
    assert topology(welded.positions, welded.triangles)["boundary_edges"] == 0
    # Switching the cells off in the panel brings the cracks back (and on again closes them).
    obj.planet.transition_cells = False
    bpy.ops.planet.refresh()
    welded = weld_chunks(list(stream.chunks.values()))
    assert topology(welded.positions, welded.triangles)["boundary_edges"] > 0
