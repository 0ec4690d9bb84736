"""Baking planets into permanent meshes: welded, closed, with UVs, renderable, exportable, undoable."""

import time

import numpy as np
import pytest
from helpers import chunk_objects, make_camera, make_planet, orphan_meshes


def baked_objects(bpy, planet):
    return [o for o in bpy.data.objects if o.get("voxel_planet_baked") == planet.planet.uid]


def mesh_arrays(obj):
    me = obj.data
    co = np.zeros(len(me.vertices) * 3, np.float32)
    me.vertices.foreach_get("co", co)
    tri = np.zeros(len(me.loops), np.int32)
    me.loops.foreach_get("vertex_index", tri)
    return co.reshape(-1, 3).astype(np.float64), tri.reshape(-1, 3)


def ext_stream(installed):
    import sys

    return sys.modules[f"{installed.__name__}.schedule.stream"]


def edges_of(tri):
    e = np.sort(np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]]), axis=1)
    return np.unique(e, axis=0, return_counts=True)


def test_bake_what_it_shows_is_welded_outward_and_hides_the_live_planet(scene, installed, bpy_session):
    bpy = bpy_session
    obj = make_planet(bpy)
    make_camera(bpy, (0, 0, 420))
    bpy.ops.planet.refresh()
    shown = sum(len(o.data.polygons) for o in chunk_objects(bpy, obj))
    assert bpy.ops.planet.bake(source="SHOWN") == {"FINISHED"}
    (baked,) = baked_objects(bpy, obj)
    co, tri = mesh_arrays(baked)
    assert len(tri) == shown
    assert len(np.unique(co, axis=0)) == len(co)  # no duplicate vertex positions: the weld is exact
    used, counts = edges_of(tri)
    assert len(used) == len(baked.data.edges)  # no loose edges
    levels = {k[0] for k in ext_stream(installed).existing_stream(obj.planet.uid).chunks}
    assert len(levels) > 1 and (counts == 2).all()  # several levels, joined by transition cells: closed
    directed = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
    assert len(np.unique(directed, axis=0)) == len(directed)  # consistent winding: each directed edge once
    assert set(map(tuple, directed.tolist())) == set(map(tuple, directed[:, ::-1].tolist()))  # and closed
    a, b, c = co[tri[:, 0]], co[tri[:, 1]], co[tri[:, 2]]
    cross = np.cross(b - a, c - a)
    outward = np.einsum("ij,ij->i", cross, (a + b + c) / 3) > 0
    area = np.linalg.norm(cross, axis=1)
    # No caves or overhangs on this planet: only where a transition cell joins two levels whose surfaces
    # disagree does the seam fold back, over a sliver of the area.
    assert area[outward].sum() > 0.998 * area.sum()
    assert baked.data.has_custom_normals
    assert {"height", "slope"} <= set(baked.data.attributes.keys())
    assert baked.data.materials[0].name == f"{obj.name} Mesh Surface"  # its own copy
    chunks = next(c for c in bpy.data.collections if c.get("voxel_planet_uid") == obj.planet.uid)
    assert chunks.hide_render and chunks.hide_viewport and chunk_objects(bpy, obj)  # hidden, not deleted


def test_uniform_bake_is_one_closed_surface(scene, installed, bpy_session):
    bpy = bpy_session
    obj = make_planet(bpy)
    assert bpy.ops.planet.bake(source="UNIFORM", level=1) == {"FINISHED"}
    (baked,) = baked_objects(bpy, obj)
    co, tri = mesh_arrays(baked)
    _, counts = edges_of(tri)
    assert (counts == 2).all()  # closed and 2-manifold: no boundary edges anywhere
    assert len(co) - len(counts) + len(tri) == 2  # a sphere


def test_too_large_uniform_bake_is_refused_before_allocating(scene, installed, bpy_session):
    bpy = bpy_session
    obj = make_planet(bpy, radius=2_000_000.0, voxel_size=1.0)
    counts = (len(bpy.data.objects), len(bpy.data.meshes), len(bpy.data.collections))
    t0 = time.perf_counter()
    with pytest.raises(RuntimeError, match="needs about .* GB"):
        bpy.ops.planet.bake(source="UNIFORM", level=0)
    assert time.perf_counter() - t0 < 2.0  # refused from the estimate, nothing generated
    assert (len(bpy.data.objects), len(bpy.data.meshes), len(bpy.data.collections)) == counts
    assert not baked_objects(bpy, obj)


def test_camera_path_bake_covers_every_frame_without_overlaps(scene, installed, bpy_session):
    bpy = bpy_session
    import sys

    lod = sys.modules[[m for m in sys.modules if m.endswith("voxel_planets.lod")][-1]]
    obj = make_planet(bpy)
    cam = make_camera(bpy, (0, 0, 340))
    cam.keyframe_insert("location", frame=1)
    cam.location = (340, 0, 0)
    cam.keyframe_insert("location", frame=11)
    assert bpy.ops.planet.bake(source="CAMERA_PATH", frame_start=1, frame_end=11, frame_step=5,
                               split_levels=True) == {"FINISHED"}
    baked = baked_objects(bpy, obj)
    assert len(baked) >= 2  # several levels
    planet, lod_settings = obj.planet.to_settings()
    finest = min(k[0] for k in lod.plan((340.0, 0.0, 0.0), planet, lod_settings))
    assert any(o.name.endswith(f"L{finest}") for o in baked)
    assert bpy.context.scene.frame_current == 1
    # Baked as one mesh, the camera path's tiling of several levels is one closed surface.
    assert bpy.ops.planet.bake(source="CAMERA_PATH", frame_start=1, frame_end=11, frame_step=5) == {"FINISHED"}
    joined = next(o for o in baked_objects(bpy, obj) if o.name == obj.planet.converted_collection.name)
    _, counts = edges_of(mesh_arrays(joined)[1])
    assert (counts == 2).all()


def test_uv_unwrap_packs_charts_without_overlap(scene, installed, bpy_session):
    bpy = bpy_session
    obj = make_planet(bpy, radius=120.0, voxel_size=6.0, amplitude=15.0)
    assert bpy.ops.planet.bake(source="UNIFORM", level=0, uvs=True) == {"FINISHED"}
    (baked,) = baked_objects(bpy, obj)
    me = baked.data
    uv = np.zeros(len(me.loops) * 2, np.float32)
    me.uv_layers[0].data.foreach_get("uv", uv)
    uv = uv.reshape(-1, 3, 2).astype(np.float64)
    assert uv.min() >= 0 and uv.max() <= 1
    # Rasterise every triangle's interior at 512^2 pixel centres: no pixel may belong to two charts.
    n = 512
    hits = np.zeros((n, n), np.int32)
    for t in uv * n:
        lo, hi = np.floor(t.min(0)).astype(int), np.ceil(t.max(0)).astype(int)
        xs, ys = np.meshgrid(np.arange(lo[0], hi[0]) + 0.5, np.arange(lo[1], hi[1]) + 0.5)
        p = np.stack([xs.ravel(), ys.ravel()], 1)
        a, b, c = t
        d = (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1])
        if abs(d) < 1e-12:
            continue
        w1 = ((p[:, 0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (p[:, 1] - a[1])) / d
        w2 = ((b[0] - a[0]) * (p[:, 1] - a[1]) - (p[:, 0] - a[0]) * (b[1] - a[1])) / d
        inside = (w1 > 1e-6) & (w2 > 1e-6) & (w1 + w2 < 1 - 1e-6)
        px = p[inside].astype(int)
        np.add.at(hits, (px[:, 1].clip(0, n - 1), px[:, 0].clip(0, n - 1)), 1)
    assert hits.max() <= 1 and (hits > 0).mean() > 0.2


@pytest.mark.render
def test_baked_planet_renders_and_round_trips_through_gltf(scene, installed, bpy_session, tmp_path):
    bpy = bpy_session
    obj = make_planet(bpy)
    cam = make_camera(bpy, (0, -900, 0))
    cam.rotation_euler = (np.pi / 2, 0, 0)
    sun = bpy.data.objects.new("Sun", bpy.data.lights.new("Sun", "SUN"))
    sun.rotation_euler = (np.pi / 2, 0, 0)
    bpy.context.scene.collection.objects.link(sun)
    assert bpy.ops.planet.bake(source="UNIFORM", level=1) == {"FINISHED"}
    (baked,) = baked_objects(bpy, obj)
    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    scene.cycles.samples = 2
    scene.render.resolution_x = scene.render.resolution_y = 96
    scene.render.filepath = str(tmp_path / "baked.png")
    bpy.ops.render.render(write_still=True)
    from PIL import Image

    rgb = np.asarray(Image.open(tmp_path / "baked.png").convert("RGB"), np.float64)
    lit = rgb.sum(axis=2) > 10
    assert lit[40:56, 40:56].all() and not lit[:4, :4].any()  # the planet in the middle, sky in the corner
    triangles = len(baked.data.polygons)
    for o in bpy.context.view_layer.objects:
        o.select_set(o == baked)
    bpy.ops.export_scene.gltf(filepath=str(tmp_path / "planet.glb"), use_selection=True)
    bpy.ops.wm.read_homefile(use_empty=True)
    bpy.ops.import_scene.gltf(filepath=str(tmp_path / "planet.glb"))
    imported = [o for o in bpy.data.objects if o.type == "MESH"]
    assert sum(len(o.data.polygons) for o in imported) == triangles


def test_bake_is_undone_cleanly(scene, installed, bpy_session):
    bpy = bpy_session
    make_planet(bpy)
    make_camera(bpy, (0, 0, 420))
    bpy.ops.planet.refresh()
    bpy.ops.ed.undo_push(message="before bake")
    names = {o.name for o in bpy.data.objects}
    bpy.ops.planet.bake("EXEC_DEFAULT", True, source="SHOWN")  # True: push an undo step, as the UI does
    assert {o.name for o in bpy.data.objects} != names
    bpy.ops.ed.undo()
    assert {o.name for o in bpy.data.objects} == names
    assert not [c for c in bpy.data.collections if c.get("voxel_planet_baked")]
    chunks = next(c for c in bpy.data.collections if c.get("voxel_planet_uid"))
    assert not chunks.hide_render and not orphan_meshes(bpy)


@pytest.mark.render
def test_base_colour_bakes_into_an_image_through_the_uvs(scene, installed, bpy_session):
    bpy = bpy_session
    obj = make_planet(bpy, radius=120.0, voxel_size=6.0, amplitude=15.0)
    obj.planet.gradient = "DESERT"
    assert bpy.ops.planet.bake(source="UNIFORM", level=0, uvs=True, bake_image=True, image_size=128) == {"FINISHED"}
    (baked,) = baked_objects(bpy, obj)
    image = next(n.image for n in baked.data.materials[0].node_tree.nodes if n.type == "TEX_IMAGE")
    px = np.array(image.pixels[:]).reshape(-1, 4)[:, :3]
    filled = px.sum(axis=1) > 0.05
    assert filled.mean() > 0.2 and image.packed_file is not None
    colour = px[filled].mean(axis=0)
    assert colour[0] > colour[2]  # desert tones: warm, from the gradient
    surface = bpy.data.materials[f"{obj.name} Surface"]  # the live planet's material is untouched
    assert baked.data.materials[0] != surface and not [n for n in surface.node_tree.nodes if n.type == "TEX_IMAGE"]


def test_weld_keys_and_their_order_are_those_of_a_row_by_row_unique(gl):
    """The weld finds distinct lattice edges through packed codes; np.unique over the rows is the
    slow, obvious way, and must give the same mesh."""
    from helpers import NOISY, generate, viewer_at
    from voxel_planets.bake.weld import edge_keys, unique_rows, weld_chunks
    from voxel_planets.core.settings import LodSettings
    from voxel_planets.lod import plan

    meshes = [m for m in generate(gl, plan(viewer_at((0.3, 0.2, 1.0), 30.0, NOISY), NOISY, LodSettings(rings=2)),
                                  NOISY) if m.triangle_count]
    assert any(m.coarse_vertices for m in meshes) and any(m.regular_edges is None for m in meshes)
    keys = edge_keys(meshes)
    _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    packed_first, packed_inverse = unique_rows(keys)
    np.testing.assert_array_equal(packed_first, first)
    np.testing.assert_array_equal(packed_inverse, inverse.ravel())
    # Columns too wide to pack in one int64 take the row-by-row path, with the same answer.
    wide = keys.copy()
    wide[:, 1:4] += np.array([1, -1, 1]) * (1 << 40) * (np.arange(len(keys)) % 2)[:, None]
    _, first, inverse = np.unique(wide, axis=0, return_index=True, return_inverse=True)
    packed_first, packed_inverse = unique_rows(wide)
    np.testing.assert_array_equal(packed_first, first)
    np.testing.assert_array_equal(packed_inverse, inverse.ravel())
    # The weld sorts only the keys of vertices on chunk faces: the others are alone with their key.
    # Against the obvious weld, every vertex's key sorted: one vertex a distinct key, and the same
    # triangles on the same positions and normals, each shared vertex the first copy that came.
    welded = weld_chunks(meshes)
    _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    assert len(welded.positions) == len(first) < len(keys)
    positions = np.concatenate([m.planet_positions() for m in meshes])[first]
    normals = np.concatenate([m.normals for m in meshes])[first]
    offsets = np.cumsum([0] + [m.vertex_count for m in meshes[:-1]])
    triangles = inverse.ravel()[np.concatenate([m.triangles.astype(np.int64) + o for m, o in zip(meshes, offsets)])]
    np.testing.assert_array_equal(welded.positions[welded.triangles], positions[triangles])
    np.testing.assert_array_equal(welded.normals[welded.triangles], normals[triangles])
    assert len(np.unique(welded.triangles)) == len(welded.positions)  # every vertex used


def test_welding_batch_by_batch_makes_the_mesh_welding_all_at_once_makes(gl):
    """A bake welds each batch as it arrives (ChunkWelder), while the generator makes the next: the
    result must be the one-shot weld's, array for array, however the meshes are cut into batches."""
    from helpers import NOISY, generate, viewer_at
    from voxel_planets.bake.weld import ChunkWelder, LevelWelders, weld_chunks
    from voxel_planets.core.settings import LodSettings
    from voxel_planets.lod import plan

    meshes = generate(gl, plan(viewer_at((0.3, 0.2, 1.0), 30.0, NOISY), NOISY, LodSettings(rings=2)), NOISY)
    assert any(not m.triangle_count for m in meshes) and len({m.key[0] for m in meshes}) > 1
    whole = weld_chunks(meshes)
    welder = ChunkWelder()
    cuts = [0, 1, 1, 7, 30, len(meshes) // 2, len(meshes)]  # an empty batch and a one-chunk batch too
    for a, b in zip(cuts, cuts[1:]):
        welder.add(meshes[a:b])
    parts = welder.finish()
    for name in ("positions", "normals", "triangles"):
        np.testing.assert_array_equal(getattr(parts, name), getattr(whole, name))
    levels = LevelWelders(split_levels=True)
    for a, b in zip(cuts, cuts[1:]):
        levels.add(meshes[a:b])
    assert levels.groups == len({m.key[0] for m in meshes}) and levels.chunks == len(meshes)
    by_level = list(levels.finish())
    assert [level for level, _ in by_level] == sorted({m.key[0] for m in meshes})
    for level, welded in by_level:
        expected = weld_chunks([m for m in meshes if m.key[0] == level])
        np.testing.assert_array_equal(welded.triangles, expected.triangles)
        np.testing.assert_array_equal(welded.positions, expected.positions)
