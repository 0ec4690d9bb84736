"""The first hour of an artist in Blender's factory startup scene, through the installed zip: a new
planet is visible, edits show without Refresh, clicking a chunk shows the planet, a conversion to mesh
stands alone, the artist's material edits survive, and long work can be cancelled."""

import threading

import numpy as np
import pytest
from helpers import PLAIN_TERRAIN, Recorder, chunk_objects, ext, mesh_digest, orphan_meshes


def render_coverage(bpy, scene, tmp_path, size=64) -> float:
    """Share of the camera's picture the planet covers (transparent film, alpha > 0.5)."""
    scene.render.engine = "CYCLES"
    scene.cycles.samples = 1
    scene.cycles.use_denoising = False
    scene.render.film_transparent = True
    scene.render.resolution_x, scene.render.resolution_y, scene.render.resolution_percentage = size, size * 9 // 16, 100
    scene.render.image_settings.file_format = "PNG"
    scene.render.image_settings.color_mode = "RGBA"
    scene.render.filepath = str(tmp_path / "coverage.png")
    bpy.ops.render.render(write_still=True)
    image = bpy.data.images.load(str(tmp_path / "coverage.png"))
    alpha = np.array(image.pixels[:]).reshape(-1, 4)[:, 3]
    bpy.data.images.remove(image)
    return float((alpha > 0.5).mean())


def small_planet(bpy, **settings):
    """Add a planet as the menu does, smaller than the default so the suite stays quick."""
    bpy.ops.planet.add(radius=settings.pop("radius", 300.0), generate=False)
    obj = bpy.context.active_object
    values = dict(voxel_size=8.0, amplitude=40.0, frequency=1 / 120, octaves=4, rings=2, min_height=0.2,
                  **PLAIN_TERRAIN)
    for name, value in {**values, **settings}.items():
        setattr(obj.planet, name, value)
    return obj


@pytest.mark.render
def test_add_in_the_factory_scene_frames_the_camera_and_shows_the_planet(factory_scene, installed, bpy_session,
                                                                           tmp_path):
    bpy = bpy_session
    scene = factory_scene
    camera = scene.camera
    assert camera is not None and (camera.matrix_world.translation.length < 20.0)  # inside any planet
    assert bpy.ops.planet.add(radius=600.0) == {"FINISHED"}
    obj = bpy.context.active_object
    planet, _ = obj.planet.to_settings()
    distance = (camera.matrix_world.translation - obj.matrix_world.translation).length
    assert distance > planet.outer_radius and camera.data.clip_end > distance + planet.outer_radius
    assert obj.empty_display_size == pytest.approx(600.0)
    assert chunk_objects(bpy, obj)
    coverage = render_coverage(bpy, scene, tmp_path)
    assert 0.05 < coverage < 0.95, coverage


def test_add_can_leave_the_camera_alone(factory_scene, installed, bpy_session):
    bpy = bpy_session
    before = factory_scene.camera.matrix_world.copy()
    assert bpy.ops.planet.add(radius=600.0, generate=False, frame_camera=False) == {"FINISHED"}
    assert factory_scene.camera.matrix_world == before


def test_the_empty_follows_the_radius(factory_scene, installed, bpy_session):
    obj = small_planet(bpy_session)
    obj.planet.radius = 450.0
    assert obj.empty_display_size == pytest.approx(450.0)


def test_a_seed_edit_regenerates_without_refresh_or_live(factory_scene, installed, bpy_session, monkeypatch):
    bpy = bpy_session
    live = ext(installed, "scene.live")
    monkeypatch.setattr(live, "AUTO_REFRESH_DELAY_S", 0.0)  # the timer's debounce, without waiting
    obj = small_planet(bpy)
    bpy.ops.planet.refresh()
    before = mesh_digest(chunk_objects(bpy, obj))
    assert not live.out_of_date(obj)
    obj.planet.seed = 99
    assert live.out_of_date(obj) and live.updating(obj) and not obj.planet.live
    assert "Out of date" in live.status_line(obj)
    for _ in range(400):  # what the timer does, tick by tick
        if not live.step(factory_scene, bpy.context.window_manager):
            break
        # The timer's pause between ticks, shortened: during a tick the generator's Python steps wait
        # for the main thread (ChunkWorker.main_thread_busy), so ticks back to back would starve it.
        threading.Event().wait(0.01)
    assert not live.updating(obj) and not live.out_of_date(obj)
    after = mesh_digest(chunk_objects(bpy, obj))
    assert after != before
    bpy.ops.planet.refresh()  # a refresh finds nothing left to do: the same geometry
    assert mesh_digest(chunk_objects(bpy, obj)) == after


def test_a_chunk_shows_the_planet_panels_and_runs_its_operators(factory_scene, installed, bpy_session):
    bpy = bpy_session
    obj = small_planet(bpy, ocean=True)
    bpy.ops.planet.refresh()
    chunk = chunk_objects(bpy, obj)[0]
    for other in bpy.context.view_layer.objects.selected:
        other.select_set(False)
    chunk.select_set(True)
    bpy.context.view_layer.objects.active = chunk
    panels = ext(installed, "panels.planet_panel")
    for cls in (*panels.VIEW3D_PANELS, *panels.OBJECT_PANELS):
        assert cls.poll(bpy.context), cls.__name__
    assert not panels.VIEW3D_PT_planet_add.poll(bpy.context)
    assert bpy.ops.planet.refresh.poll() and bpy.ops.planet.live_toggle.poll() and bpy.ops.planet.bake.poll()
    obj.planet.amplitude = 20.0
    assert bpy.ops.planet.refresh() == {"FINISHED"}
    assert ext(installed, "scene.planets").planet_of(obj.planet.ocean_object) == obj
    bpy.context.view_layer.objects.active = next(o for o in bpy.data.objects if o.name == "Cube")
    assert not bpy.ops.planet.refresh.poll()  # and the poll says why (poll_message_set)


@pytest.mark.render
def test_a_conversion_to_mesh_stands_alone(factory_scene, installed, bpy_session, tmp_path):
    bpy = bpy_session
    obj = small_planet(bpy, ocean=True)
    bpy.ops.planet.refresh()
    assert bpy.ops.planet.bake(source="SHOWN") == {"FINISHED"}
    meshes = [o for o in bpy.data.objects if o.get("voxel_planet_baked") == obj.planet.uid]
    (mesh,) = meshes
    ocean = next(o for o in bpy.data.objects if o.name.startswith(f"{obj.name} Mesh Ocean"))
    material, water = mesh.data.materials[0], ocean.data.materials[0]
    assert material != obj.planet.surface_material and water != obj.planet.ocean_material
    assert mesh.parent is None and obj.planet.converted

    # A render from a new camera builds nothing for the converted planet: its hidden chunks stay.
    hidden = mesh_digest(chunk_objects(bpy, obj))
    factory_scene.camera.location = (0.0, -500.0, 200.0)
    bpy.context.view_layer.update()
    render_coverage(bpy, factory_scene, tmp_path, size=32)
    assert mesh_digest(chunk_objects(bpy, obj)) == hidden
    assert not bpy.ops.planet.refresh.poll()

    # Deleting the planet keeps the mesh whole, with its material and ocean.
    triangles = len(mesh.data.polygons)
    bpy.data.objects.remove(obj)
    bpy.context.view_layer.update()
    assert mesh.name in bpy.data.objects and len(mesh.data.polygons) == triangles
    assert mesh.data.materials[0] == material and material.name in bpy.data.materials
    assert ocean.name in bpy.data.objects and ocean.data.materials[0] == water
    assert not orphan_meshes(bpy)


def renders(scene, o) -> bool:
    """Whether a render of the scene's first view layer includes the object: neither it nor every
    collection path to it is disabled for renders or excluded."""
    def paths(layer, ok):
        ok = ok and not layer.exclude and not layer.collection.hide_render
        if o.name in layer.collection.objects:
            yield ok
        for child in layer.children:
            yield from paths(child, ok)

    return not o.hide_render and any(paths(scene.view_layers[0].layer_collection, True))


def shown_planets(bpy, scene, obj) -> dict[str, list]:
    """What renders of the planet, by where it comes from: its live chunks and shells ("live"), and
    each conversion's meshes, by collection name."""
    props = obj.planet
    live = [o for o in bpy.data.objects if o.type == "MESH" and renders(scene, o)
            and (o.get("voxel_planet_uid") == props.uid or o in (props.ocean_object, props.atmosphere_object,
                                                                  props.clouds_object))]
    conversions = {c.name: [o for o in c.objects if renders(scene, o)] for c in bpy.data.collections
                   if c.get("voxel_planet_baked") == props.uid}
    return {name: objs for name, objs in {"live": live, **conversions}.items() if objs}


@pytest.mark.parametrize("hide", ["HIDE", "EXCLUDE"])
def test_restore_brings_the_live_planet_back_and_hides_the_copy(factory_scene, installed, bpy_session, hide):
    bpy = bpy_session
    obj = small_planet(bpy, ocean=True)
    bpy.ops.planet.refresh()
    bpy.ops.planet.bake(source="SHOWN")
    coll = obj.planet.converted_collection
    assert set(shown_planets(bpy, factory_scene, obj)) == {coll.name}  # one planet: the mesh
    assert bpy.ops.planet.restore(hide_converted=hide) == {"FINISHED"}
    assert not obj.planet.converted and not obj.planet.chunk_collection.hide_render
    assert bpy.ops.planet.refresh.poll()
    shown = shown_planets(bpy, factory_scene, obj)
    assert set(shown) == {"live"} and shown["live"]  # one planet: the live one, its sea once
    baked = [o for o in bpy.data.objects if o.get("voxel_planet_baked") == obj.planet.uid]
    assert baked and all(o.name in bpy.data.objects for o in baked)  # the artist's mesh stays, hidden
    assert obj.planet.converted_collection == coll and coll.name in bpy.data.collections

    # Converting again keeps the hidden copy, under its own name, and shows only the new one.
    assert bpy.ops.planet.bake(source="SHOWN") == {"FINISHED"}
    second = obj.planet.converted_collection
    assert second != coll and second.name == f"{coll.name} 2" and coll.name in bpy.data.collections
    assert set(shown_planets(bpy, factory_scene, obj)) == {second.name}
    assert all(o.name.startswith(second.name) for o in second.objects)

    # Asked to, a conversion replaces the previous one, leaving nothing of it behind.
    bpy.ops.planet.restore(hide_converted=hide)
    kinds = ("objects", "meshes", "materials", "collections")
    counts = {kind: len(getattr(bpy.data, kind)) for kind in kinds}
    second_name = second.name
    assert bpy.ops.planet.bake(source="SHOWN", replace_previous=True) == {"FINISHED"}
    third = obj.planet.converted_collection
    assert third.name == second_name and set(shown_planets(bpy, factory_scene, obj)) == {third.name}
    assert {kind: len(getattr(bpy.data, kind)) for kind in kinds} == counts  # the old copy went whole
    assert coll.name in bpy.data.collections  # the first copy was not asked about: it stays
    assert not orphan_meshes(bpy)
    assert not [m for m in bpy.data.materials if m.users == 0 and m.name.startswith(obj.name)]


def test_restore_says_where_the_copy_went(factory_scene, installed, bpy_session):
    bpy = bpy_session
    obj = small_planet(bpy)
    bpy.ops.planet.refresh()
    bpy.ops.planet.bake(source="SHOWN")
    restore = ext(installed, "operators.restore_planet").PLANET_OT_restore
    reports = []
    op = type("Op", (), {"hide_converted": "HIDE", "report": lambda self, kind, text: reports.append(text)})()
    assert restore.execute(op, bpy.context) == {"FINISHED"}
    assert reports == [f"{obj.name} Mesh hidden; delete it if you no longer need it"]


def test_ramp_edits_survive_ocean_and_setting_edits(factory_scene, installed, bpy_session):
    bpy = bpy_session
    surface = ext(installed, "material.surface")
    obj = small_planet(bpy, ocean=True)
    bpy.ops.planet.refresh()
    ramp = obj.planet.surface_material.node_tree.nodes[surface.GRADIENT].color_ramp
    ramp.elements[0].color = (1.0, 0.0, 1.0, 1.0)
    ramp.elements.new(0.5).color = (0.0, 1.0, 0.0, 1.0)
    stops = [(e.position, tuple(e.color)) for e in ramp.elements]
    obj.planet.ocean_color = (0.2, 0.3, 0.4, 1.0)
    obj.planet.ocean_emission = 2.0
    obj.planet.ocean = False
    obj.planet.ocean = True
    obj.planet.ocean_level = 5.0
    obj.planet.amplitude = 30.0
    bpy.ops.planet.refresh()
    assert [(e.position, tuple(e.color)) for e in ramp.elements] == stops
    obj.planet.gradient = "MOON"  # choosing a gradient preset is what replaces the ramp
    assert [(e.position, tuple(e.color)) for e in ramp.elements] != stops


def test_a_cancelled_background_refresh_leaves_the_planet_as_it_was(factory_scene, installed, bpy_session):
    bpy = bpy_session
    refresh = ext(installed, "scene.refresh")
    obj = small_planet(bpy)
    bpy.ops.planet.refresh()
    shown = mesh_digest(chunk_objects(bpy, obj))
    meshes_before = len(bpy.data.meshes)
    obj.planet.seed = 5
    obj.planet.voxel_size = 4.0  # many chunks: still running when it is cancelled
    build = refresh.BackgroundBuild(obj, factory_scene)
    assert build.keys and not build.finished()
    build.cancel()
    assert build.finished() and mesh_digest(chunk_objects(bpy, obj)) == shown
    assert len(bpy.data.meshes) == meshes_before and not orphan_meshes(bpy)


def test_a_background_refresh_builds_what_a_synchronous_one_does(factory_scene, installed, bpy_session):
    bpy = bpy_session
    refresh = ext(installed, "scene.refresh")
    obj = small_planet(bpy)
    bpy.ops.planet.refresh()
    obj.planet.seed = 8
    build = refresh.BackgroundBuild(obj, factory_scene)
    while not build.finished():
        assert 0.0 <= build.fraction <= 1.0
    report = refresh.refresh_planet(obj, factory_scene, prepared=build.meshes())
    assert report.prefetched == report.built > 0  # nothing generated on the main thread
    background = mesh_digest(chunk_objects(bpy, obj))
    bpy.ops.planet.clear()
    bpy.ops.planet.refresh()
    assert mesh_digest(chunk_objects(bpy, obj)) == background


def test_a_user_preset_keeps_the_hand_edited_look(factory_scene, installed, bpy_session):
    bpy = bpy_session
    surface = ext(installed, "material.surface")
    obj = small_planet(bpy, seed=321)
    bpy.ops.planet.refresh()
    nodes = obj.planet.surface_material.node_tree.nodes
    ramp = nodes[surface.GRADIENT].color_ramp
    ramp.elements[0].color = (0.9, 0.1, 0.6, 1.0)
    nodes[surface.ROCK_MIX].inputs[7].default_value = (0.5, 0.4, 0.3, 1.0)
    obj.planet.rock_slope_start = 0.3
    edited = surface.look_of(obj.planet.surface_material)
    assert bpy.ops.planet.preset_add(name="Hand Made") == {"FINISHED"}
    obj.planet.gradient = "LAVA"  # replaces the ramp
    obj.planet.seed = 1
    assert surface.look_of(obj.planet.surface_material) != edited
    path = ext(installed, "operators.planet_presets").preset_path("Hand Made")
    assert bpy.ops.script.execute_preset(filepath=str(path), menu_idname="PLANET_MT_presets") == {"FINISHED"}
    assert surface.look_of(obj.planet.surface_material) == edited and obj.planet.seed == 321
    assert obj.planet.rock_slope_start == pytest.approx(0.3)


@pytest.mark.render
def test_renders_use_the_render_detail_and_the_viewport_its_own(factory_scene, installed, bpy_session, tmp_path):
    bpy = bpy_session
    stream_mod = ext(installed, "schedule.stream")
    obj = small_planet(bpy, voxel_size=8.0, render_voxel_size=4.0)
    factory_scene.camera.location = (0.0, -420.0, 120.0)
    bpy.context.view_layer.update()
    bpy.ops.planet.refresh()
    assert stream_mod.existing_stream(obj.planet.uid).settings.voxel_size == 8.0
    render_coverage(bpy, factory_scene, tmp_path, size=32)  # render handlers build with the render detail
    assert stream_mod.existing_stream(obj.planet.uid).settings.voxel_size == 4.0
    bpy.ops.planet.refresh()
    assert stream_mod.existing_stream(obj.planet.uid).settings.voxel_size == 8.0


@pytest.mark.slow
def test_the_preferences_choose_the_generator(factory_scene, installed, bpy_session):
    bpy = bpy_session
    api = ext(installed, "gpu.api")
    prefs = bpy.context.preferences.addons[installed.__name__].preferences
    obj = small_planet(bpy)
    try:
        prefs.backend = "CPU"
        bpy.ops.planet.refresh()
        assert api.backend_status().startswith("CPU fallback: CPU backend requested")
        cpu = mesh_digest(chunk_objects(bpy, obj))
    finally:
        prefs.backend = "AUTO"
    bpy.ops.planet.clear()
    bpy.ops.planet.refresh()
    assert api.backend_status().startswith("GPU: OpenGL, ")
    assert mesh_digest(chunk_objects(bpy, obj)) == cpu  # the same planet either way
    gl = vertex_arrays(chunk_objects(bpy, obj))
    try:
        prefs.backend = "WGPU"  # WebGPU, as a Mac gets it (Vulkan here), from the zip's bundled wheels
        bpy.ops.planet.clear()
        bpy.ops.planet.refresh()
        status = api.backend_status()
        assert status.startswith("GPU: ") and "OpenGL" not in status, status
        webgpu = vertex_arrays(chunk_objects(bpy, obj))
    finally:
        prefs.backend = "AUTO"
    assert gl.keys() == webgpu.keys()
    for name, (co, loops) in gl.items():  # the same mesh, to the float rounding WebGPU allows
        np.testing.assert_array_equal(loops, webgpu[name][1])
        np.testing.assert_allclose(co, webgpu[name][0], atol=1e-4 * obj.planet.voxel_size * 8)


def vertex_arrays(objects) -> dict:
    """Object name -> (vertex coordinates, loop vertex indices)."""
    out = {}
    for o in objects:
        co = np.zeros(len(o.data.vertices) * 3, np.float32)
        o.data.vertices.foreach_get("co", co)
        loops = np.zeros(len(o.data.loops), np.int32)
        o.data.loops.foreach_get("vertex_index", loops)
        out[o.name] = (co, loops)
    return out


def test_an_edit_during_a_background_refresh_is_not_shown_stale(factory_scene, installed, bpy_session):
    bpy = bpy_session
    refresh = ext(installed, "scene.refresh")
    obj = small_planet(bpy)
    build = refresh.BackgroundBuild(obj, factory_scene)
    obj.planet.seed = 77  # while it generates
    while not build.finished():
        pass
    assert build.meshes_for(obj) == []
    refresh.refresh_planet(obj, factory_scene, prepared=build.meshes_for(obj))
    edited = mesh_digest(chunk_objects(bpy, obj))
    bpy.ops.planet.clear()
    bpy.ops.planet.refresh()
    assert mesh_digest(chunk_objects(bpy, obj)) == edited  # the seed-77 planet, not the build's


def test_the_panel_shows_work_in_progress(factory_scene, installed, bpy_session):
    bpy = bpy_session
    panels = ext(installed, "panels.planet_panel")
    converting = ext(installed, "operators.bake_planet").CONVERTING
    running = ext(installed, "operators.refresh_planet").RUNNING
    refresh = ext(installed, "scene.refresh")
    obj = small_planet(bpy)
    build = refresh.BackgroundBuild(obj, factory_scene)
    running[obj.planet.uid], converting[obj.planet.uid] = build, 0.4
    try:
        layout = Recorder(bpy)
        panels.draw_planet(layout, obj)
    finally:
        running.pop(obj.planet.uid)
        converting.pop(obj.planet.uid)
        build.cancel()
    shown = [text for kind, text in layout.calls if kind == "progress"]
    assert shown == [f"Generating {len(build.keys):,} chunks… Esc cancels", "Converting to mesh… Esc cancels"]
