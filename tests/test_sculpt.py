"""Sculpting a planet in Blender through the installed extension: stamps and strokes are data that
rebuild only what they reach, undo and redo, save and reload, duplicate, bake, and refuse bad input."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from helpers import chunk_objects, ext, make_camera, make_planet, mesh_digest, orphan_meshes

ROOT = Path(__file__).resolve().parent.parent
SURFACE_TOP = (0.0, 0.0, 300.0)  # a point on the test planet's surface band, under the camera


def _stamp(bpy, undo=False, **options):
    """The stamp operator at an explicit point, as a script or a headless job calls it (undo: pushing
    an undo step, as the interface does)."""
    values = dict(mode="SUBTRACT", source="POINT", location=SURFACE_TOP, radius=30.0, strength=1.0, blend=0.0)
    values.update(options)
    return bpy.ops.planet.stamp("EXEC_DEFAULT", undo, **values)


def _shown_vertices(bpy, obj) -> np.ndarray:
    out = []
    for o in chunk_objects(bpy, obj):
        co = np.zeros(len(o.data.vertices) * 3, np.float32)
        o.data.vertices.foreach_get("co", co)
        out.append(co.reshape(-1, 3).astype(np.float64) + np.array(o.matrix_world.translation))
    return np.concatenate(out)


def _chunk_reached(key, lo, hi, centre, reach, voxel_size) -> bool:
    """Brute force: the chunk's sample box (apron included) meets the sphere edit's box [lo, hi] and
    comes nearer its centre than `reach` (the radius plus the fade)."""
    step, size = 1 << key[0], 16 << key[0]
    origin = np.array(key[1:], dtype=np.float64) * size
    a, b = (origin - step) * voxel_size, (origin + size + step) * voxel_size
    return bool(((a <= hi) & (b >= lo)).all()) and np.linalg.norm(np.clip(centre, a, b) - centre) < reach


def test_stamp_then_undo_restores_the_meshes_exactly(scene, installed, bpy_session):
    bpy = bpy_session
    obj = make_planet(bpy)
    make_camera(bpy, (0, 0, 380))
    bpy.ops.planet.refresh()
    before = mesh_digest(chunk_objects(bpy, obj))
    name = obj.name
    bpy.ops.ed.undo_push(message="before stamp")
    assert _stamp(bpy, undo=True) == {"FINISHED"}
    after = mesh_digest(chunk_objects(bpy, obj))
    assert after != before
    bpy.ops.ed.undo()
    obj = bpy.data.objects[name]  # undo made new Python objects for the planet's data
    assert not obj.planet.get("edits")
    bpy.context.view_layer.objects.active = obj
    bpy.ops.planet.refresh()
    assert mesh_digest(chunk_objects(bpy, obj)) == before
    bpy.ops.ed.redo()
    obj = bpy.data.objects[name]
    bpy.context.view_layer.objects.active = obj
    assert len(ext(installed, "properties.edits").stored_edits(obj.planet)) == 1
    bpy.ops.planet.refresh()
    assert mesh_digest(chunk_objects(bpy, obj)) == after
    assert not orphan_meshes(bpy)


def test_a_stamp_rebuilds_exactly_the_chunks_its_bounds_reach(scene, installed, bpy_session):
    bpy = bpy_session
    stream_mod = ext(installed, "schedule.stream")
    reference = ext(installed, "gpu.reference").ReferenceBackend()
    obj = make_planet(bpy)
    make_camera(bpy, (0, 0, 380))
    bpy.ops.planet.refresh()
    stream = stream_mod.existing_stream(obj.planet.uid)
    levels = set()
    for n, where in enumerate([SURFACE_TOP, (0.0, 0.0, -300.0)]):  # under the camera, and the far side
        shown_before = dict(stream.chunks)
        assert _stamp(bpy, mode="ADD", location=where, radius=20.0, blend=6.0) == {"FINISHED"}
        planet, _ = obj.planet.to_settings()
        lo, hi = planet.edits.bounds_for(planet.voxel_size)
        # The radius, where the fade starts (1.25 blend), the fade (the blend, at least two voxels).
        reach = 20.0 + 1.25 * 6.0 + max(6.0, 2 * planet.voxel_size)
        reached = {k for k in shown_before
                   if _chunk_reached(k, lo[n], hi[n], np.array(where), reach, planet.voxel_size)}
        rebuilt = {k for k, mesh in stream.chunks.items() if shown_before.get(k) is not mesh}
        assert reached and rebuilt == reached  # the chunks its box reaches, and nothing else
        levels |= {k[0] for k in reached}
        # Brute force: the chunks whose meshes the edit changes are among those rebuilt.
        keys = sorted(shown_before)
        masks = [shown_before[k].transitions for k in keys]
        previous = planet.base if n == 0 else type(planet)(**{**planet.__dict__, "edits": planet.edits.head(n)})
        plain = reference.generate(keys, previous, transitions=masks)
        edited = reference.generate(keys, planet, transitions=masks)
        changed = {k for k, a, b in zip(keys, plain, edited)
                   if a.positions.shape != b.positions.shape or not np.array_equal(a.positions, b.positions)}
        assert changed and changed <= rebuilt
    assert len(levels) >= 2  # a fine level near the camera, a coarse one far from it


def test_a_dig_removes_ground_and_a_raise_adds_it_above_the_band(scene, installed, bpy_session):
    bpy = bpy_session
    obj = make_planet(bpy)
    make_camera(bpy, (0, 0, 420))
    bpy.ops.planet.refresh()
    planet, _ = obj.planet.to_settings()
    top = np.array(SURFACE_TOP)
    ground = _shown_vertices(bpy, obj)
    near = ground[np.linalg.norm(ground - top, axis=1) < 18.0]
    assert len(near) > 0  # the surface passes through the dig site
    assert _stamp(bpy, radius=25.0) == {"FINISHED"}
    dug = _shown_vertices(bpy, obj)
    assert not (np.linalg.norm(dug - top, axis=1) < 18.0).any()  # hollow inside the sphere
    # A floating ball above the highest the terrain reaches: the band grows to show it.
    ball = np.array([0.0, 0.0, planet.outer_radius + 40.0])
    assert _stamp(bpy, mode="ADD", location=tuple(ball), radius=15.0) == {"FINISHED"}
    shown = _shown_vertices(bpy, obj)
    distance = np.linalg.norm(shown - ball, axis=1)
    on_ball = shown[np.abs(distance - 15.0) < 2.0]
    assert len(on_ball) > 50 and np.abs(distance[distance < 30.0] - 15.0).max() < 3.0  # within 3/8 voxel


def test_edits_survive_save_reload_and_duplicate(scene, installed, bpy_session, tmp_path):
    bpy = bpy_session
    edits_mod = ext(installed, "properties.edits")
    sculpt = ext(installed, "scene.sculpt")
    core = ext(installed, "core.edits")
    obj = make_planet(bpy)
    rng = np.random.default_rng(5)
    points = rng.normal(size=(10_000, 3))
    points = points / np.linalg.norm(points, axis=1, keepdims=True) * 300.0
    rows = [core.make_edit("ADD" if i % 2 else "SUBTRACT", p, 2.0 + i % 7, 1.0, 1.0) for i, p in enumerate(points)]
    sculpt.add_stamps(obj, rows, show=False)
    digest = edits_mod.stored_edits(obj.planet).digest
    path, name = tmp_path / "sculpted.blend", obj.name
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    bpy.ops.wm.open_mainfile(filepath=str(path))
    obj = bpy.data.objects[name]
    edits_mod._decoded.clear()  # read from the file, not from memory
    edits = edits_mod.stored_edits(obj.planet)
    assert len(edits) == 10_000 and edits.digest == digest
    assert obj.planet.to_settings()[0].edits == edits
    bpy.ops.object.select_all(action="DESELECT")
    obj.select_set(True)
    bpy.context.view_layer.objects.active = obj
    bpy.ops.object.duplicate()
    copy = bpy.context.active_object
    assert copy != obj and edits_mod.stored_edits(copy.planet).digest == digest
    sculpt.truncate_edits(copy, 0, show=False)  # editing the copy leaves the original alone
    assert len(edits_mod.stored_edits(copy.planet)) == 0
    assert edits_mod.stored_edits(obj.planet).digest == digest


def test_a_stroke_stamps_at_its_spacing_and_cancels_whole(scene, installed, bpy_session):
    bpy = bpy_session
    sculpt = ext(installed, "scene.sculpt")
    edits_mod = ext(installed, "properties.edits")
    obj = make_planet(bpy)
    sculpt.stamp(obj, "ADD", SURFACE_TOP, 10.0, show=False)
    stroke = sculpt.Stroke(obj, "SUBTRACT", radius=20.0, strength=0.5, blend=4.0, spacing=0.5)
    path = [(x, 0.0, 300.0) for x in np.linspace(-50.0, 50.0, 23)]
    for point in path:
        stroke.add_point(point, show=False)
    edits = edits_mod.stored_edits(obj.planet)
    centres = edits.array[1:, 2:5]
    assert len(centres) == stroke.stamps == 11  # 100 units at 10 apart, the first at the start
    assert np.allclose(np.diff(centres[:, 0]), 10.0)
    assert edits_mod.stored_strokes(obj.planet).tolist() == [1, 12]  # the stamp, then the stroke
    lines = sculpt.stroke_summaries(obj)
    assert lines[0].startswith("2. Dig: 11 stamps") and lines[1].startswith("1. Raise: 1 stamp,")
    stroke.cancel()
    assert len(edits_mod.stored_edits(obj.planet)) == 1
    assert edits_mod.stored_strokes(obj.planet).tolist() == [1]


@pytest.mark.parametrize("options, message", [
    (dict(radius=0.0), "Stamp radius must be > 0"),
    (dict(radius=400.0), "beyond the planet"),
    (dict(strength=0.0), "Stamp strength"),
    (dict(source="OBJECT", target="Nothing Here"), "does not exist"),
])
def test_bad_stamps_say_why_and_add_nothing(scene, installed, bpy_session, options, message):
    bpy = bpy_session
    obj = make_planet(bpy)
    make_camera(bpy, (0, 0, 380))
    bpy.ops.planet.refresh()
    before = mesh_digest(chunk_objects(bpy, obj))
    objects, meshes = len(bpy.data.objects), len(bpy.data.meshes)
    with pytest.raises(RuntimeError, match=message):
        _stamp(bpy, **options)
    assert not obj.planet.get("edits") and mesh_digest(chunk_objects(bpy, obj)) == before
    assert (len(bpy.data.objects), len(bpy.data.meshes)) == (objects, meshes)


def test_non_finite_stamp_locations_are_refused(scene, installed, bpy_session):
    bpy = bpy_session
    sculpt = ext(installed, "scene.sculpt")
    obj = make_planet(bpy)
    for bad in [(float("nan"), 0.0, 300.0), (0.0, float("inf"), 0.0)]:
        with pytest.raises(ValueError, match="Stamp location"):
            sculpt.stamp(obj, "ADD", bad, 10.0, show=False)
    assert not obj.planet.get("edits")


def test_stamp_at_the_cursor_in_the_factory_scene_and_clear(factory_scene, installed, bpy_session):
    bpy = bpy_session
    bpy.ops.planet.add(radius=300.0)  # the artist's path: Add, with its first build
    obj = bpy.context.active_object
    obj.planet.rings = 2
    obj.planet.atmosphere = obj.planet.clouds = False
    bpy.context.scene.cursor.location = (0.0, -300.0, 0.0)
    bpy.context.scene.planet_brush.radius = 35.0
    assert bpy.ops.planet.stamp("INVOKE_DEFAULT", source="CURSOR", mode="SUBTRACT") == {"FINISHED"}
    edits = ext(installed, "properties.edits").stored_edits(obj.planet)
    assert len(edits) == 1 and edits.array[0, 8] == 35.0  # the brush's radius, from the panel
    assert np.allclose(edits.array[0, 2:5], (0.0, -300.0, 0.0))
    assert bpy.ops.planet.clear_edits() == {"FINISHED"}
    assert not obj.planet.get("edits") and not orphan_meshes(bpy)


def test_a_rough_stamp_from_the_brush_changes_the_ground_and_older_files_read_smooth(scene, installed,
                                                                                    bpy_session, tmp_path):
    """The brush's Roughness reaches the stamp (its mesh differs from a smooth stamp's there), and a file
    from before roughness, whose rows are a column shorter, reads as the same smooth edits."""
    bpy = bpy_session
    edits_mod = ext(installed, "properties.edits")
    obj = make_planet(bpy)
    make_camera(bpy, (0, 0, 380))
    bpy.ops.planet.refresh()
    digests = {}
    for roughness in (0.0, 0.9):
        bpy.context.scene.planet_brush.roughness = roughness
        assert _stamp(bpy, mode="ADD", radius=40.0, roughness=roughness) == {"FINISHED"}
        assert edits_mod.stored_edits(obj.planet).array[-1, -1] == pytest.approx(roughness)
        digests[roughness] = mesh_digest(chunk_objects(bpy, obj))
        assert bpy.ops.planet.clear_edits() == {"FINISHED"}
    assert digests[0.0] != digests[0.9]
    smooth = edits_mod.stored_edits(obj.planet)
    assert len(smooth) == 0
    _stamp(bpy, mode="ADD", radius=40.0, roughness=0.0)
    now = edits_mod.stored_edits(obj.planet)
    props = obj.planet
    old = np.ascontiguousarray(now.array[:, :11]).ravel()  # as a file from before roughness holds it
    for key in ("edits", "edit_columns"):
        del props[key]
    props["edits"] = old
    props["edits_digest"] = "from-an-older-file"
    edits_mod._decoded.clear()
    assert edits_mod.stored_edits(props) == now  # the same edits, smooth


def test_a_bake_of_an_edited_planet_contains_the_edit(scene, installed, bpy_session):
    bpy = bpy_session
    obj = make_planet(bpy, voxel_size=8.0)
    planet, _ = obj.planet.to_settings()
    ball = (0.0, 0.0, planet.outer_radius + 30.0)  # only the edit puts surface here
    assert _stamp(bpy, mode="ADD", location=ball, radius=14.0) == {"FINISHED"}
    assert bpy.ops.planet.bake(source="UNIFORM", level=0) == {"FINISHED"}
    baked = [o for o in bpy.data.objects if o.type == "MESH" and o.get("voxel_planet_baked")]
    assert baked
    co = np.concatenate([np.array([(o.matrix_world @ v.co)[:] for v in o.data.vertices]) for o in baked])
    distance = np.linalg.norm(co - np.array(ball), axis=1)
    assert (np.abs(distance - 14.0) < 3.0).sum() > 30


TWO_PROCESS_SCRIPT = """
import hashlib, sys
sys.path.insert(0, ROOT)
from tools import repo_package
repo_package.load(offline=True)
from voxel_planets.core.edits import Edits, make_edit
from voxel_planets.core.settings import LodSettings, PlanetSettings
from voxel_planets.gpu.api import generate_chunks
from voxel_planets.lod import plan, transition_masks

rows = [make_edit("SUBTRACT", (0, 0, 300), 25.0, 1.0, 4.0), make_edit("ADD", (10, 0, 320), 12.0, 0.7, 3.0),
        make_edit("FLATTEN", (0, 20, 300), 30.0, 1.0, 5.0)]
planet = PlanetSettings(radius=300.0, voxel_size=4.0, edits=Edits(rows))
keys = sorted(plan((0, 0, 330), planet, LodSettings(rings=2)))
masks = transition_masks(frozenset(keys))
h = hashlib.sha256()
for mesh in generate_chunks(keys, planet, transitions=[masks[k] for k in keys]):
    h.update(mesh.positions.tobytes() + mesh.triangles.tobytes() + mesh.normals.tobytes())
print(h.hexdigest())
"""


@pytest.mark.subprocess
def test_two_processes_make_the_same_bytes_for_the_same_edits():
    script = TWO_PROCESS_SCRIPT.replace("ROOT", repr(str(ROOT)))
    out = [subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True).stdout.split()[-1]
           for _ in range(2)]
    assert out[0] == out[1] and len(out[0]) == 64


def test_the_sculpt_panel_shows_the_brush_the_count_and_the_last_strokes(scene, installed, bpy_session):
    from helpers import Recorder

    bpy = bpy_session
    panels = ext(installed, "panels.planet_panel")
    sculpt = ext(installed, "scene.sculpt")
    obj = make_planet(bpy)
    layout = Recorder(bpy)
    panels.draw_edits(layout, obj)
    assert ("label", "No edits yet") in layout.calls
    assert {("operator", "planet.sculpt"), ("operator", "planet.stamp"), ("operator", "planet.clear_edits")} <= set(
        layout.calls)
    assert {("prop", name) for name in ("mode", "shape", "radius", "strength", "blend", "spacing")} <= set(layout.calls)
    sculpt.stamp(obj, "ADD", SURFACE_TOP, 10.0, show=False)
    sculpt.stamp(obj, "FLATTEN", SURFACE_TOP, 30.0, blend=5.0, show=False)
    layout = Recorder(bpy)
    panels.draw_edits(layout, obj)
    labels = [text for kind, text in layout.calls if kind == "label"]
    assert "2 edits" in labels
    assert labels[-2:] == ["2. Flatten: 1 stamp, radius 30", "1. Raise: 1 stamp, radius 10"]
