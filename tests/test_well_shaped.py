"""Well-shaped triangles (PlanetSettings.well_shaped_triangles): crossings kept 7/64 of an edge
from its ends, and the plan's agreement bits letting vertices on chunk borders move out of the
transition cells' way. Each test pins one property the clean-up keeps or gives, with it on; the plain
mesher (off) is the comparison.
"""

from dataclasses import replace

import numpy as np
import pytest
from helpers import (
    CAVES,
    NOISY,
    assert_closed_plan,
    generate,
    min_angles,
    topology,
    viewer_at,
)
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from voxel_planets.bake import weld_chunks
from voxel_planets.core.chunks import FACES, agree_edge_bit, agree_face_bit, chunk_step, face_axes, face_bit
from voxel_planets.core.settings import LodSettings, PlanetSettings
from voxel_planets.gpu.edge_clamp import WELL_SHAPED_T_MIN
from voxel_planets.gpu.layout import CELLS
from voxel_planets.gpu.reference import ReferenceBackend, density_grid
from voxel_planets.gpu.reference_mc import chunk_mesh_arrays
from voxel_planets.lod import plan, transition_masks

directions = st.tuples(*[st.floats(-1, 1) for _ in range(3)]).filter(lambda d: np.linalg.norm(d) > 0.2)
PLAIN = {planet: replace(planet, well_shaped_triangles=False) for planet in (NOISY, CAVES)}


def cell_angles(meshes, planet):
    """Every triangle's smallest angle (degrees), measured in cell units."""
    return np.concatenate([min_angles(m.positions / (planet.voxel_size * chunk_step(m.key)), m.triangles)
                           for m in meshes if m.triangle_count])


def chunks_without_transitions(planet, count=24):
    keys = sorted(plan(viewer_at((0.3, 0.2, 1.0), 30.0, planet), planet, LodSettings(rings=2)))
    masks = transition_masks(keys)
    return [k for k in keys if not masks[k]][:count]


@pytest.mark.slow
@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(direction=directions, altitude=st.floats(-20, 300), rings=st.integers(1, 3), caves=st.booleans())
def test_plans_have_no_slivers_and_stay_closed(gl, direction, altitude, rings, caves):
    planet = CAVES if caves else NOISY
    keys = plan(viewer_at(direction, altitude, planet), planet, LodSettings(rings=rings))
    meshes = generate(gl, keys, planet)
    shaped = cell_angles(meshes, planet)
    plain = cell_angles(generate(gl, keys, PLAIN[planet]), planet)
    assert len(shaped) == len(plain)  # the same triangles: only positions change
    assert (shaped < 5).mean() <= 0.005 and (plain < 5).mean() > 0.03
    assert (shaped < 1).mean() <= 1e-3 and (plain < 1).mean() > 0.005
    assert_closed_plan(meshes, planet)


def test_crossings_stay_on_their_edges_and_move_along_them_only_a_little(gl):
    keys = chunks_without_transitions(NOISY)
    shaped = gl.generate(keys, NOISY)
    plain = gl.generate(keys, PLAIN[NOISY])
    moved = 0
    for a, b in zip(shaped, plain):
        np.testing.assert_array_equal(a.triangles, b.triangles)
        if not a.vertex_count:
            continue
        step = NOISY.voxel_size * chunk_step(a.key)
        pa, pb = a.positions / step, b.positions / step
        off_lattice = np.abs(pa - np.round(pa)) > 1e-4
        assert (off_lattice.sum(axis=1) == 1).all()  # still on one lattice edge each
        along = np.argmax(off_lattice, axis=1)
        rows = np.arange(len(pa))
        t = pa[rows, along] - np.floor(pa[rows, along])
        assert (t >= WELL_SHAPED_T_MIN - 1e-4).all() and (t <= 1 - WELL_SHAPED_T_MIN + 1e-4).all()
        shift = pa - pb
        shift[rows, along] = 0
        assert np.abs(shift).max() < 1e-4  # moved along its edge only...
        assert np.abs(pa - pb).max() <= WELL_SHAPED_T_MIN + 1e-4  # ...by 7/64 of a cell at most
        moved += int((np.abs(pa - pb).max(axis=1) > 1e-4).sum())
    assert moved > 100


def test_area_stays_within_half_a_percent_of_scikit_image():
    from skimage.measure import marching_cubes, mesh_surface_area

    ours = theirs = 0.0
    compared = 0
    for key in chunks_without_transitions(NOISY, count=40):
        grid = density_grid(key, NOISY)
        d = grid[1:-1, 1:-1, 1:-1]
        if not d.min() < 0 < d.max():
            continue
        verts, faces, _, _ = marching_cubes(d, level=0.0, method="lorensen")
        pos, _, tri, *_ = chunk_mesh_arrays(grid, 1.0, well_shaped=True)
        plain = chunk_mesh_arrays(grid, 1.0, well_shaped=False)[2]
        if len(plain) != len(faces):
            continue  # an ambiguous cell resolved the other way: another surface, by design
        a, b, c = (pos[tri[:, i]].astype(np.float64) for i in range(3))
        ours += 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1).sum()
        theirs += mesh_surface_area(verts, faces)
        compared += 1
    assert compared >= 10
    assert abs(ours / theirs - 1) < 0.005


def facing_share(meshes) -> float:
    """The share of triangles that face the way their vertex normals point."""
    agree = total = 0
    for m in meshes:
        p, t = m.positions.astype(np.float64), m.triangles
        face = np.cross(p[t[:, 1]] - p[t[:, 0]], p[t[:, 2]] - p[t[:, 0]])
        agree += int((np.einsum("ij,ij->i", face, m.normals[t].sum(axis=1)) > 0).sum())
        total += len(t)
    assert total > 1000
    return agree / total


@pytest.mark.parametrize("planet", [NOISY, CAVES], ids=["rough", "caves"])
def test_normals_come_from_the_density_gradient(gl, planet):
    keys = chunks_without_transitions(planet, count=12)
    gpu = gl.generate(keys, planet)
    for g, r in zip(gpu, ReferenceBackend().generate(keys, planet)):
        np.testing.assert_allclose(g.normals, r.normals, atol=1e-3)
        if g.vertex_count:
            np.testing.assert_allclose(np.linalg.norm(g.normals, axis=1), 1.0, atol=1e-5)
    # The gradient's normals point the way the triangles face (outward, counter-clockwise), at least
    # as often as with the plain mesher.
    plain = facing_share(gl.generate(keys, PLAIN[planet]))
    shaped = facing_share(gpu)
    assert shaped >= min(plain, 0.999) - 0.002


@settings(max_examples=15, deadline=None)
@given(direction=directions, altitude=st.floats(-30, 600), rings=st.integers(1, 3))
def test_agreement_bits_are_the_same_for_every_chunk_that_shares_a_vertex(direction, altitude, rings):
    keys = plan(viewer_at(direction, altitude, NOISY), NOISY, LodSettings(rings=rings))
    masks = transition_masks(keys)
    agreeing = 0
    for key, mask in masks.items():
        if not mask:
            continue
        for a, side in FACES:
            if mask & agree_face_bit(a, side):
                agreeing += 1
                d = [0, 0, 0]
                d[a] = 2 * side - 1
                neighbour = (key[0], key[1] + d[0], key[2] + d[1], key[3] + d[2])
                across = [face_bit(b, s) for b in range(3) if b != a for s in (0, 1)]
                assert neighbour in masks and not mask & face_bit(a, side)
                assert [bool(masks[neighbour] & f) for f in across] == [bool(mask & f) for f in across]
                if masks[neighbour]:
                    assert masks[neighbour] & agree_face_bit(a, 1 - side)
        for e in range(3):
            u, v = face_axes(e)
            for su in (0, 1):
                for sv in (0, 1):
                    if not mask & agree_edge_bit(e, su, sv):
                        continue
                    for flip_u, flip_v in ((1, 0), (0, 1), (1, 1)):
                        c = [key[1], key[2], key[3]]
                        c[u] += (2 * su - 1) * flip_u
                        c[v] += (2 * sv - 1) * flip_v
                        other = (key[0], *c)
                        assert other in masks
                        if masks[other]:  # it sees the same edge from its side
                            assert masks[other] & agree_edge_bit(e, su ^ flip_u, sv ^ flip_v)
    # A plan with no agreeing face or edge holds the property trivially: hypothesis looks for plans that
    # have some (and fails if it finds none).
    assume(agreeing)


def test_vertices_on_borders_between_parents_move_out_of_the_transition_cells(gl):
    """The plain mesher leaves a transition face's vertices on the face where it meets another parent's
    chunk, so they nearly meet the coarse vertices there: slivers. With agreement they move in, and those
    left on the face are exactly the ones whose other face (or edge) does not agree."""
    keys = sorted(plan(viewer_at((0.3, 0.2, 1.0), 30.0, NOISY), NOISY, LodSettings(rings=2)))
    masks = transition_masks(keys)
    chosen = [k for k in keys if masks[k] & 0x3F]
    left = {}
    for planet in (NOISY, PLAIN[NOISY]):
        meshes = gl.generate(chosen, planet, transitions=[masks[k] for k in chosen])
        count = 0
        for m in meshes:
            p = m.positions[: m.vertex_count - m.coarse_vertices] / (planet.voxel_size * chunk_step(m.key))
            on_transition = np.zeros(len(p), dtype=bool)
            on_other = []
            for a, side in FACES:
                on = p[:, a] == (side * CELLS)
                if m.transitions & face_bit(a, side):
                    on_transition |= on
                else:
                    on_other.append((on, a, side))
            for i in np.nonzero(on_transition)[0]:
                others = [(a, side) for on, a, side in on_other if on[i]]
                assert others  # only a vertex shared with a same-level chunk stays on a transition face
                count += 1
                if planet is NOISY and len(others) == 1:
                    assert not m.transitions & agree_face_bit(*others[0])
        left[planet.well_shaped_triangles] = count
    assert left[False] > 20 and left[True] < left[False] / 2


def test_the_setting_is_validated_by_name():
    with pytest.raises(ValueError, match="planet.well_shaped_triangles"):
        PlanetSettings(well_shaped_triangles=1)


def test_the_panel_toggle_brings_the_plain_mesher_back(scene, installed, bpy_session):
    from helpers import chunk_objects, ext, make_camera, make_planet

    bpy = bpy_session
    obj = make_planet(bpy, voxel_size=4.0, rings=1, amplitude=40.0, frequency=1 / 90, octaves=5)
    make_camera(bpy, (20.0, -85.0, 370.0))
    bpy.ops.planet.refresh()
    stream = ext(installed, "schedule.stream").existing_stream(obj.planet.uid)

    def shown_slivers():
        angles = np.concatenate([min_angles(np.array([v.co[:] for v in o.data.vertices]),
                                            np.array([p.vertices[:] for p in o.data.polygons]))
                                 for o in chunk_objects(bpy, obj) if len(o.data.polygons)])
        return (angles < 1).mean()

    assert obj.planet.well_shaped_triangles
    shaped = shown_slivers()
    obj.planet.well_shaped_triangles = False
    bpy.ops.planet.refresh()
    plain = shown_slivers()
    assert shaped <= 1e-3 < 0.005 < plain
    welded = weld_chunks(list(stream.chunks.values()))
    assert topology(welded.positions, welded.triangles)["boundary_edges"] == 0


def test_masks_are_the_same_whichever_way_neighbours_are_looked_up(monkeypatch):
    from voxel_planets.lod import transitions

    keys = plan(viewer_at((0.3, -0.8, 0.5), 40.0, CAVES), CAVES, LodSettings(rings=3))
    dense = transition_masks(keys)
    monkeypatch.setattr(transitions._Lookup, "DENSE_LIMIT", 0)
    assert transition_masks(keys) == dense
    assert any(m >> 6 for m in dense.values())
