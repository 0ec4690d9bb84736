"""Planets in Blender through the installed extension: refresh, region writes, render-time LOD, two
processes, deletion and duplicates. Live streaming and the safety cases around it (undo, reload,
scene switches, disabling mid-generation) are in test_live_streaming.py."""

import subprocess
import sys
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from helpers import chunk_objects, ext, make_camera, make_planet, mesh_digest, orphan_meshes

ROOT = Path(__file__).resolve().parent.parent


def test_refresh_builds_exactly_the_planned_chunks(scene, installed, bpy_session):
    bpy = bpy_session
    lod, stream_mod = ext(installed, "lod"), ext(installed, "schedule.stream")
    obj = make_planet(bpy)
    make_camera(bpy, (0, 0, 380))
    assert bpy.ops.planet.refresh() == {"FINISHED"}
    planet, lod_settings = obj.planet.to_settings()
    expected = lod.plan((0.0, 0.0, 380.0), planet, lod_settings)
    stream = stream_mod.existing_stream(obj.planet.uid)
    assert set(stream.chunks) == set(expected) and not stream.pending
    objects = chunk_objects(bpy, obj)
    assert 0 < len(objects) <= 1000
    assert sum(len(o.data.polygons) for o in objects) == stream.triangles > 1000
    assert all(o.parent == obj and o.data.materials[0].name == f"{obj.name} Surface" for o in objects)
    assert all("height" in o.data.attributes and "slope" in o.data.attributes for o in objects)


def test_region_meshes_carry_the_edges_blenders_own_pass_makes(scene, installed, bpy_session):
    """Pieces made beside the main thread (a job's prepare) carry their edges, so a region write skips
    mesh.update()'s edge pass: they must be exactly the edges Blender derives from the faces, with each
    corner pointing at the edge to the face's next corner."""
    bpy = bpy_session
    writer, edges_mod = ext(installed, "scene.mesh_writer"), ext(installed, "core.mesh_edges")
    regions, stream_mod = ext(installed, "core.regions"), ext(installed, "schedule.stream")
    obj = make_planet(bpy, rings=2)
    make_camera(bpy, (0, 0, 380))
    assert bpy.ops.planet.refresh() == {"FINISHED"}
    stream = stream_mod.existing_stream(obj.planet.uid)
    groups = [sorted(keys) for keys in stream.by_region.values()]
    assert len(groups) > 3
    meshes = [stream.chunks[k] for keys in groups for k in keys]
    regions.EDGE_RUN_TRIANGLES, run = 5000, regions.EDGE_RUN_TRIANGLES  # several runs, cut mid-region
    try:
        pieces = dict(zip((m.key for m in meshes), regions.pieces_with_edges(meshes, stream.settings)))
    finally:
        regions.EDGE_RUN_TRIANGLES = run
    for keys in groups:
        merged = regions.merge_pieces([pieces[k] for k in keys])
        ours, theirs = bpy.data.meshes.new("supplied edges"), bpy.data.meshes.new("edges by Blender")
        try:
            writer.fill_region_mesh(ours, merged)
            writer.fill_mesh(theirs, merged.positions, merged.normals, merged.triangles, merged.floats)
            assert not ours.validate(verbose=False)  # nothing for Blender to correct
            got, want = (np.zeros(2 * len(m.edges), np.int32) for m in (ours, theirs))
            ours.attributes[".edge_verts"].data.foreach_get("value", got)
            theirs.attributes[".edge_verts"].data.foreach_get("value", want)
            corner_edges = np.zeros(len(ours.loops), np.int32)
            ours.attributes[".corner_edge"].data.foreach_get("value", corner_edges)
        finally:
            bpy.data.meshes.remove(ours)
            bpy.data.meshes.remove(theirs)
        edges = got.reshape(-1, 2)
        assert np.array_equal(edges, np.unique(np.sort(want.reshape(-1, 2), axis=1), axis=0))
        corners = merged.triangles.ravel()
        following = merged.triangles[:, (1, 2, 0)].ravel()
        assert np.array_equal(edges[corner_edges], np.stack([np.minimum(corners, following),
                                                             np.maximum(corners, following)], axis=1))
    # A main-thread write leaves the edges to Blender: no piece of the refresh carries them.
    assert all(stream.pieces_of(keys)[0].edges is None for keys in groups)
    # The function on its own, also where vertex and corner counts need more than 63 bits of code.
    rng = np.random.default_rng(5)
    triangles = rng.integers(0, 40, size=(200, 3))
    triangles = triangles[(triangles[:, 0] != triangles[:, 1]) & (triangles[:, 1] != triangles[:, 2])
                          & (triangles[:, 0] != triangles[:, 2])]
    for vertex_count in (40, 1 << 30):
        edges, corner_edges = edges_mod.triangle_edges(triangles, vertex_count)
        pairs = np.sort(np.stack([triangles.ravel(), triangles[:, (1, 2, 0)].ravel()], axis=1), axis=1)
        assert np.array_equal(edges, np.unique(pairs, axis=0)) and np.array_equal(edges[corner_edges], pairs)


def test_fill_mesh_writes_triangles_normals_and_point_attributes(scene, installed, bpy_session):
    bpy = bpy_session
    writer = ext(installed, "scene.mesh_writer")
    rng = np.random.default_rng(3)
    for faces in (0, 5, 3000, writer.CACHED_FACES + 7):  # the loop starts' cache grows, then is bypassed
        positions = rng.normal(size=(faces + 2, 3)).astype(np.float32)
        normals = positions / np.linalg.norm(positions, axis=1, keepdims=True)
        triangles = np.stack([np.arange(faces), np.arange(faces) + 1, np.arange(faces) + 2], axis=1)
        height = rng.random(faces + 2).astype(np.float32)
        mesh = bpy.data.meshes.new("fill test")
        try:
            writer.fill_mesh(mesh, positions, normals, triangles, {"height": height})
            assert len(mesh.polygons) == faces
            if not faces:
                continue
            starts = np.zeros(faces, np.int32)
            mesh.polygons.foreach_get("loop_start", starts)
            corners = np.zeros(3 * faces, np.int32)
            mesh.attributes[".corner_vert"].data.foreach_get("value", corners)
            assert (starts == np.arange(0, 3 * faces, 3)).all() and (corners == triangles.ravel()).all()
            got = np.zeros(3 * len(positions), np.float32)
            mesh.attributes["position"].data.foreach_get("vector", got)
            assert (got == positions.ravel()).all()
            values = np.zeros(len(positions), np.float32)
            mesh.attributes["height"].data.foreach_get("value", values)
            assert (values == height).all()
            corner_normals = np.array([n.vector[:] for n in mesh.corner_normals[:30]])
            assert np.allclose(corner_normals, normals[triangles.ravel()[:30]], atol=1e-5)
        finally:
            bpy.data.meshes.remove(mesh)
    assert writer.triangle_loop_starts(4) == [0, 3, 6, 9]


def test_camera_move_rewrites_only_the_regions_the_diff_touches(scene, installed, bpy_session):
    bpy = bpy_session
    lod, regions = ext(installed, "lod"), ext(installed, "core.regions")
    stream_mod = ext(installed, "schedule.stream")
    obj = make_planet(bpy, rings=2)
    cam = make_camera(bpy, (0, 0, 330))
    bpy.ops.planet.refresh()
    stream = stream_mod.existing_stream(obj.planet.uid)
    before_plan = frozenset(stream.chunks)
    before = {o.name: mesh_digest([o]) for o in chunk_objects(bpy, obj)}
    cam.location = (260, 0, 180)  # several chunks away: past the hysteresis
    bpy.context.view_layer.update()
    bpy.ops.planet.refresh()
    planet, lod_settings = obj.planet.to_settings()
    after_plan = lod.plan((260.0, 0.0, 180.0), planet, lod_settings)
    assert frozenset(stream.chunks) == after_plan != before_plan
    step = lod.diff(before_plan, after_plan, (260.0, 0.0, 180.0), planet)
    allowed = {f"{obj.name}.{regions.region_label(regions.region_of(k))}" for k in (*step.to_build, *step.to_drop)}
    after = {o.name: mesh_digest([o]) for o in chunk_objects(bpy, obj)}
    changed = {name for name in after if before.get(name) != after[name]} | (set(before) - set(after))
    assert changed and changed <= allowed


def test_moving_rotating_scaling_the_empty_moves_its_chunks(scene, installed, bpy_session):
    bpy = bpy_session
    obj = make_planet(bpy)
    make_camera(bpy, (0, 0, 1200))
    bpy.ops.planet.refresh()
    obj.location = (1000, -50, 20)
    obj.rotation_euler = (0.3, 0.2, 1.0)
    obj.scale = (2, 2, 2)
    bpy.context.view_layer.update()
    for o in chunk_objects(bpy, obj):
        expected = np.array(obj.matrix_world) @ np.array(o.matrix_local)
        assert np.allclose(np.array(o.matrix_world), expected, atol=1e-3)
    centre = np.array(obj.matrix_world.translation)
    o = chunk_objects(bpy, obj)[0]
    co = np.array(o.matrix_world @ o.data.vertices[0].co)
    assert 2 * 300 - 1 <= np.linalg.norm(co - centre) <= 2 * 345


@pytest.mark.slow
def test_two_planets_in_one_scene_keep_their_own_chunks(scene, installed, bpy_session):
    bpy = bpy_session
    a = make_planet(bpy, location=(0, 0, 0))
    b = make_planet(bpy, location=(5000, 0, 0), seed=9)
    make_camera(bpy, (2500, 0, 2000))
    for obj in (a, b):
        bpy.context.view_layer.objects.active = obj
        assert bpy.ops.planet.refresh() == {"FINISHED"}
    assert chunk_objects(bpy, a) and chunk_objects(bpy, b)
    assert not set(chunk_objects(bpy, a)) & set(chunk_objects(bpy, b))


def test_invalid_settings_report_an_error_and_create_nothing(scene, installed, bpy_session):
    bpy = bpy_session
    obj = make_planet(bpy)
    make_camera(bpy, (0, 0, 400))
    obj.planet.radius = 5e6
    obj.planet.voxel_size = 1e-3  # more than 2^29 voxels from the centre
    counts = (len(bpy.data.objects), len(bpy.data.meshes), len(bpy.data.collections))
    with pytest.raises(RuntimeError, match="Voxel Size"):
        bpy.ops.planet.refresh()  # the operator's ERROR report becomes a RuntimeError in scripts
    assert (len(bpy.data.objects), len(bpy.data.meshes), len(bpy.data.collections)) == counts
    assert "Voxel Size" in ext(installed, "scene.live").settings_error(obj)  # as the panel labels it


def test_changing_voxel_size_keeps_every_chunk_on_the_planet(scene, installed, bpy_session):
    bpy = bpy_session
    obj = make_planet(bpy, voxel_size=16.0)
    make_camera(bpy, (0, 0, 900))
    bpy.ops.planet.refresh()
    obj.planet.voxel_size = 8.0
    bpy.ops.planet.refresh()
    for o in chunk_objects(bpy, obj):
        co = np.zeros(len(o.data.vertices) * 3, np.float32)
        o.data.vertices.foreach_get("co", co)
        r = np.linalg.norm(co.reshape(-1, 3) + np.array(o.location), axis=1)
        # The band's 300..340, plus what linear interpolation and the crossings' clamp (7/64 of a
        # cell: 3.5 units at level 2) may put a vertex off it.
        assert r.min() >= 295 and r.max() <= 345, o.name


def test_deleting_the_planet_removes_its_chunks_and_leaves_no_orphans(scene, installed, bpy_session):
    bpy = bpy_session
    obj = make_planet(bpy, ocean=True)
    make_camera(bpy, (0, 0, 400))
    bpy.ops.planet.refresh()
    uid = obj.planet.uid
    assert chunk_objects(bpy, obj)
    bpy.data.objects.remove(obj)
    bpy.context.view_layer.update()  # depsgraph_update_post cleans up
    assert not [o for o in bpy.data.objects if o.get("voxel_planet_uid") == uid]
    assert not [c for c in bpy.data.collections if c.get("voxel_planet_uid") == uid]
    assert not orphan_meshes(bpy)
    assert not [m for m in bpy.data.materials if m.get("voxel_planet_uid") == uid]
    assert ext(installed, "schedule.stream").existing_stream(uid) is None


def test_clear_removes_chunks_and_data(scene, installed, bpy_session):
    bpy = bpy_session
    obj = make_planet(bpy)
    make_camera(bpy, (0, 0, 400))
    bpy.ops.planet.refresh()
    assert bpy.ops.planet.clear() == {"FINISHED"}
    assert not chunk_objects(bpy, obj) and not orphan_meshes(bpy)


def test_timed_region_writes_start_only_where_they_fit(installed, bpy_session, monkeypatch):
    """A live tick's first region write goes where its learned cost ends it within a grace of the
    deadline (else the next tick's goes whatever the time); a further one only where it fits."""
    writer = ext(installed, "scene.write_budget")
    cost = writer.WriteCost(seconds_per_triangle=1e-6, fixed_s=0.0)
    cost.observe(10_000, 0.02)  # slower than thought: learned quickly
    assert cost.per_triangle == pytest.approx(1.5e-6)
    cost.observe(10_000, 0.0)  # faster: trusted slowly
    assert cost.per_triangle == pytest.approx(1.35e-6)
    cost.observe(10, 1.0)  # a small write is all fixed cost: no rate from it
    assert cost.per_triangle == pytest.approx(1.35e-6)

    monkeypatch.setattr(writer, "write_cost", writer.WriteCost(seconds_per_triangle=1e-6, fixed_s=0.0))
    stream = SimpleNamespace(chunks={"a": SimpleNamespace(triangle_count=5_000)}, writes_waited=False)
    now = time.perf_counter()

    def wait(stream, keys, written, deadline):
        return writer.WriteBudget(deadline).waits(stream, keys, written)

    assert not wait(stream, ["a"], 0, now + 1.0)  # the first, in time
    assert wait(stream, ["a"], 0, now - 1.0)  # the first, past the deadline: next tick
    grace = writer.FIRST_WRITE_GRACE_S  # 5 ms estimated, ending within the grace or after it
    assert not wait(stream, ["a"], 0, time.perf_counter() + 0.006 - grace)
    assert wait(stream, ["a"], 0, time.perf_counter() + 0.004 - grace)
    stream.writes_waited = True
    assert not wait(stream, ["a"], 0, now - 1.0)  # ...where it goes whatever the time
    assert wait(stream, ["a"], 1, time.perf_counter() + 0.002)  # 5 ms estimated, 2 ms left
    assert not wait(stream, ["a"], 1, time.perf_counter() + 0.5)


ANIMATED = """
import sys, hashlib
import bpy, addon_utils
addon_utils.enable({module!r}, default_set=True)
bpy.ops.wm.open_mainfile(filepath={path!r})
bpy.context.scene.frame_set({frame})
h = hashlib.sha256()
import numpy as np
for o in sorted((o for o in bpy.data.objects if "voxel_planet_uid" in o), key=lambda o: o.name):
    co = np.zeros(len(o.data.vertices) * 3, np.float32); o.data.vertices.foreach_get("co", co)
    h.update(o.name.encode() + co.tobytes())
print("DIGEST", h.hexdigest(), len(bpy.data.objects), flush=True)
"""


def animated_scene(bpy, path):
    obj = make_planet(bpy)
    cam = make_camera(bpy, (0, 0, 340))
    cam.keyframe_insert("location", frame=1)
    cam.location = (0, 300, 150)
    cam.keyframe_insert("location", frame=2)
    cam.location = (300, 0, 150)
    cam.keyframe_insert("location", frame=3)
    scene = bpy.context.scene
    scene.frame_start, scene.frame_end = 1, 3
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    return obj


@pytest.mark.subprocess
def test_two_processes_build_identical_geometry_for_a_frame(scene, installed, bpy_session, tmp_path):
    bpy = bpy_session
    path = tmp_path / "animated.blend"
    animated_scene(bpy, path)
    digests = []
    for frame in (2, 2):
        code = ANIMATED.format(module=installed.__name__, path=str(path), frame=frame)
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300,
                             env=_same_user_env())
        assert out.returncode == 0, out.stderr[-3000:]
        digests.append(next(line for line in out.stdout.splitlines() if line.startswith("DIGEST")))
    assert digests[0] == digests[1]


def _same_user_env():
    import os

    return dict(os.environ)


@pytest.mark.render
def test_animation_render_gets_per_frame_lod(scene, installed, bpy_session, tmp_path):
    bpy = bpy_session
    obj = animated_scene(bpy, tmp_path / "animated.blend")
    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    scene.cycles.samples = 1
    scene.render.resolution_x = scene.render.resolution_y = 32
    scene.render.filepath = str(tmp_path / "frame_")
    seen = {}

    def record(scene_, depsgraph):  # runs after the extension's own frame_change_post handler
        if depsgraph.mode != "RENDER":
            return
        stream = ext(installed, "schedule.stream").existing_stream(obj.planet.uid)
        camera = scene_.camera.evaluated_get(depsgraph).matrix_world.translation
        seen[scene_.frame_current] = (frozenset(stream.chunks), tuple(camera))

    bpy.app.handlers.frame_change_post.append(record)
    try:
        bpy.ops.render.render(animation=True)
    finally:
        bpy.app.handlers.frame_change_post.remove(record)
    assert sorted(seen) == [1, 2, 3]
    lod = ext(installed, "lod")
    planet, lod_settings = obj.planet.to_settings()
    for frame, (chunks, camera) in seen.items():
        assert chunks == lod.plan(camera, planet, lod_settings), frame
    assert len({chunks for chunks, _ in seen.values()}) == 3
    assert all((tmp_path / f"frame_000{f}.png").exists() for f in (1, 2, 3))


def test_layer_properties_reach_the_generator(scene, installed, bpy_session):
    bpy = bpy_session
    obj = make_planet(bpy, cave_frequency=1 / 40, cave_depth_min=8.0, cave_depth_max=60.0,
                      continent_threshold=-0.8)  # continents on below leave nearly all of it land
    make_camera(bpy, (0, 0, 400))
    bpy.ops.planet.refresh()
    plain = ext(installed, "schedule.stream").existing_stream(obj.planet.uid).triangles
    for name in ("continents", "ridges", "warp", "terraces", "caves"):
        setattr(obj.planet, name, True)
    planet, _ = obj.planet.to_settings()
    layers = planet.layers
    assert (layers.continents, layers.ridges, layers.warp, layers.terraces, layers.caves) == (True,) * 5
    assert abs(layers.cave_frequency - 1 / 40) < 1e-9 and planet.inner_radius < 300 - 60
    bpy.ops.planet.refresh()
    stream = ext(installed, "schedule.stream").existing_stream(obj.planet.uid)
    assert stream.settings == planet and stream.triangles > plain  # cave walls add surface


def test_a_duplicated_planet_gets_its_own_identity(scene, installed, bpy_session):
    bpy = bpy_session
    obj = make_planet(bpy)
    make_camera(bpy, (0, 0, 420))
    bpy.ops.planet.refresh()
    before = {o.name for o in chunk_objects(bpy, obj)}
    copy = obj.copy()  # what Shift+D does: the settings, uid included, come along
    copy.location = (2000, 0, 0)
    bpy.context.scene.collection.objects.link(copy)
    bpy.context.view_layer.update()
    assert copy.planet.uid != obj.planet.uid
    assert {o.name for o in chunk_objects(bpy, obj)} == before  # the original keeps its chunks
    bpy.context.view_layer.objects.active = copy
    bpy.ops.planet.refresh()
    assert chunk_objects(bpy, copy) and not set(chunk_objects(bpy, copy)) & set(chunk_objects(bpy, obj))
    assert all(o.parent == copy for o in chunk_objects(bpy, copy))


def test_a_planet_finds_what_it_owns_by_pointer_after_renames(scene, installed, bpy_session):
    bpy = bpy_session
    obj = make_planet(bpy, ocean=True)
    make_camera(bpy, (0, 0, 420))
    bpy.ops.planet.refresh()
    props = obj.planet
    coll, surface, ocean = props.chunk_collection, props.surface_material, props.ocean_object
    assert coll is not None and surface is not None and ocean is not None
    assert set(coll.objects) - {ocean} == set(chunk_objects(bpy, obj))
    regions = {o.name for o in chunk_objects(bpy, obj)}
    obj.name, coll.name, surface.name = "Kepler", "My Chunks", "Rock and Grass"
    props.amplitude = 35.0  # every region is rewritten
    bpy.ops.planet.refresh()
    assert props.chunk_collection == coll and props.surface_material == surface and props.ocean_object == ocean
    assert {o.name for o in chunk_objects(bpy, obj)} == regions  # refilled in place, not made anew
    assert len([c for c in bpy.data.collections if c.get("voxel_planet_uid") == props.uid]) == 1
    assert all(o.data.materials[0] == surface for o in chunk_objects(bpy, obj))


def test_a_duplicated_planet_keeps_the_artists_look_on_its_own_copy(scene, installed, bpy_session):
    bpy = bpy_session
    obj = make_planet(bpy, ocean=True)
    make_camera(bpy, (0, 0, 420))
    bpy.ops.planet.refresh()
    ramp = obj.planet.surface_material.node_tree.nodes[ext(installed, "material.surface").GRADIENT].color_ramp
    ramp.elements[0].color = (1.0, 0.0, 1.0, 1.0)  # the artist's edit
    copy = obj.copy()
    bpy.context.scene.collection.objects.link(copy)
    bpy.context.view_layer.update()
    mine, theirs = copy.planet.surface_material, obj.planet.surface_material
    assert mine is not None and mine != theirs and copy.planet.chunk_collection is None
    nodes = mine.node_tree.nodes[ext(installed, "material.surface").GRADIENT]
    assert tuple(nodes.color_ramp.elements[0].color) == (1.0, 0.0, 1.0, 1.0)
    bpy.data.objects.remove(obj)  # deleting the original leaves the copy's look alone
    bpy.context.view_layer.update()
    assert copy.planet.surface_material == mine and mine.name in bpy.data.materials
    bpy.context.view_layer.objects.active = copy
    bpy.ops.planet.refresh()
    assert chunk_objects(bpy, copy) and all(o.data.materials[0] == mine for o in chunk_objects(bpy, copy))
