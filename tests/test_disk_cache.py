"""The disk cache as an artist meets it (installed zip, factory scene): a planet built once is read
back from disk after its chunks were cleared, with the same geometry; the scene's own folder (relative
to the .blend, as on a farm's shared storage) takes the preferences' place; the preferences show the
cache and Clear Cache empties it; off means off."""

from __future__ import annotations

from pathlib import Path

import pytest
from helpers import chunk_objects, ext, make_camera, make_planet, mesh_digest


@pytest.fixture
def prefs(installed, bpy_session, tmp_path):
    """The extension's preferences with the disk cache on in a folder of the test's own."""
    p = bpy_session.context.preferences.addons[installed.__name__].preferences
    p.cache_folder = str(tmp_path / "prefs_cache")
    p.use_disk_cache = True
    yield p
    p.use_disk_cache = False  # the other tests measure generation itself
    p.cache_folder = ""


def rebuild(bpy, installed, obj):
    """Clear the planet's chunks and what the process remembers of them, then refresh it."""
    bpy.context.view_layer.objects.active = obj
    assert bpy.ops.planet.clear() == {"FINISHED"} and not chunk_objects(bpy, obj)
    return ext(installed, "scene.refresh").refresh_planet(obj, bpy.context.scene)


def test_a_cleared_planet_comes_back_from_disk_unchanged(factory_scene, installed, bpy_session, prefs, tmp_path):
    bpy = bpy_session
    api = ext(installed, "gpu.api")
    cache = api.shared_cache()
    assert cache is not None and cache.folder == Path(prefs.cache_folder)
    obj = make_planet(bpy)
    make_camera(bpy, (0.0, -420.0, 120.0))
    first = rebuild(bpy, installed, obj)
    shown = mesh_digest(chunk_objects(bpy, obj))
    assert first.built and cache.writes >= first.built and cache.size_bytes() > 0
    hits = cache.hits
    again = rebuild(bpy, installed, obj)
    assert again.built == first.built and cache.hits - hits == again.built  # every chunk read, none made
    assert mesh_digest(chunk_objects(bpy, obj)) == shown

    status = ext(installed, "properties.preferences").cache_status(cache)
    assert " MB in " in status and prefs.cache_folder in status
    assert bpy.ops.planet.clear_cache() == {"FINISHED"} and cache.size_bytes() == 0
    hits = cache.hits
    rebuild(bpy, installed, obj)
    assert cache.hits == hits and mesh_digest(chunk_objects(bpy, obj)) == shown  # generated again, the same


def test_the_scene_folder_beside_the_blend_wins_and_off_means_off(factory_scene, installed, bpy_session, prefs,
                                                                  tmp_path):
    bpy = bpy_session
    api = ext(installed, "gpu.api")
    obj = make_planet(bpy)
    make_camera(bpy, (0.0, -420.0, 120.0))
    farm = tmp_path / "shared"
    farm.mkdir()
    bpy.ops.wm.save_as_mainfile(filepath=str(farm / "planet.blend"))
    bpy.context.scene.planet_cache_folder = "//planet_cache"
    assert api.shared_cache().folder == farm / "planet_cache"
    rebuild(bpy, installed, obj)
    assert list((farm / "planet_cache").rglob("*.chunk"))
    assert not Path(prefs.cache_folder).exists() or not list(Path(prefs.cache_folder).rglob("*.chunk"))
    bpy.ops.wm.save_mainfile()
    bpy.context.scene.planet_cache_folder = ""
    assert api.shared_cache().folder == Path(prefs.cache_folder)
    bpy.ops.wm.open_mainfile(filepath=str(farm / "planet.blend"))  # the file brings its folder back
    assert api.shared_cache().folder == farm / "planet_cache"

    prefs.use_disk_cache = False
    assert api.shared_cache() is None
    assert bpy.ops.planet.clear_cache() == {"CANCELLED"}


def test_a_folder_that_cannot_be_written_says_so_once_and_the_planet_still_builds(
        factory_scene, installed, bpy_session, prefs, tmp_path):
    bpy = bpy_session
    api = ext(installed, "gpu.api")
    blocker = tmp_path / "a file"
    blocker.write_text("")
    bpy.context.scene.planet_cache_folder = str(blocker / "cache")  # under a file: nothing can be written
    obj = make_planet(bpy)
    make_camera(bpy, (0.0, -420.0, 120.0))
    bpy.context.view_layer.objects.active = obj
    assert bpy.ops.planet.refresh() == {"FINISHED"} and chunk_objects(bpy, obj)
    cache = api.shared_cache()
    assert cache.folder == blocker / "cache" and "generating instead" in cache.problem and cache.problem_shown
    assert bpy.ops.planet.refresh() == {"FINISHED"}  # the warning is not repeated; the planet stands
