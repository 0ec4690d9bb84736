"""Live streaming through the installed extension: the timer's ticks follow the camera without holes,
make ahead what a moving camera heads for, take settings edits, and stay safe through undo and redo,
a file reload, scene switches and disabling the add-on mid-generation."""

import threading
from pathlib import Path

import numpy as np
import pytest
from helpers import chunk_objects, ext, make_camera, make_planet, orphan_meshes

ROOT = Path(__file__).resolve().parent.parent

def run_live_until_complete(installed, bpy, obj, max_ticks=400, check=None):
    live = ext(installed, "scene.live")
    stream_mod = ext(installed, "schedule.stream")
    obj.planet.live = True
    for _ in range(max_ticks):
        live.step(bpy.context.scene, bpy.context.window_manager, budget_s=0.008)
        stream = stream_mod.existing_stream(obj.planet.uid)
        if check:
            check(stream)
        if stream is not None and stream.complete and not stream.touched and stream.plan:
            return stream
        threading.Event().wait(0.01)
    raise AssertionError("live streaming did not complete")


def covers(shown, plan):
    """Every chunk of the plan lies inside shown chunks (equal, coarser ancestor or finer children)."""
    shown = set(shown)
    levels = sorted({k[0] for k in shown})
    for key in plan:
        if key in shown or any((lv, key[1] >> (lv - key[0]), key[2] >> (lv - key[0]),
                                key[3] >> (lv - key[0])) in shown for lv in levels if lv > key[0]):
            continue
        # Finer old chunks still shown where the new coarse one is not in yet (only the ones with
        # surface ever existed, so one is enough).
        if not any(k[0] < key[0] and (k[1] >> (key[0] - k[0]), k[2] >> (key[0] - k[0]),
                                            k[3] >> (key[0] - k[0])) == key[1:] for k in shown):
            return False
    return True


def test_live_streaming_follows_the_camera_without_holes(scene, installed, bpy_session):
    bpy = bpy_session
    obj = make_planet(bpy)
    cam = make_camera(bpy, (0, 0, 340))
    first = run_live_until_complete(installed, bpy, obj)
    planet, lod_settings = obj.planet.to_settings()
    lod = ext(installed, "lod")
    assert set(first.chunks) == set(lod.plan((0.0, 0.0, 340.0), planet, lod_settings))
    shown_before = frozenset(first.chunks)
    cam.location = (0, 250, 250)
    bpy.context.view_layer.update()

    partial = []

    def no_hole(stream):
        # While the new plan streams in, old chunks stay until their replacements are in.
        assert covers(stream.chunks, stream.plan)
        partial.append(bool(stream.pending))

    done = run_live_until_complete(installed, bpy, obj, check=no_hole)
    assert any(partial)  # the check saw the planet mid-refresh, not just before and after
    assert set(done.chunks) == set(done.plan) != shown_before
    assert sum(len(o.data.polygons) for o in chunk_objects(bpy, obj)) == done.triangles
    assert ext(installed, "scene.live").status_line(obj).startswith("0 chunks pending")


@pytest.mark.slow
def test_live_mode_makes_what_a_moving_camera_heads_for_ahead(scene, installed, bpy_session):
    """Live mode looks ahead as the frame loop does: while the camera moves steadily, the chunks of the
    plans it heads for are made in the ticks before each switch and the regions they change are filled,
    so a switch takes chunks that are ready and swaps meshes in; no hole opens on the way, and nothing
    the look-ahead made is left behind as orphan data."""
    bpy = bpy_session
    live = ext(installed, "scene.live")
    obj = make_planet(bpy)
    cam = make_camera(bpy, (0, 0, 340))
    stream = run_live_until_complete(installed, bpy, obj)
    plan, switches = stream.plan, 0
    for tick in range(160):
        angle = 0.02 * tick  # about 7 units a tick, a chunk (128 units) in 19 ticks
        cam.location = (0.0, 340.0 * np.sin(angle), 340.0 * np.cos(angle))
        bpy.context.view_layer.update()
        live.step(bpy.context.scene, bpy.context.window_manager, budget_s=0.03)
        assert covers(stream.chunks, stream.plan)
        switches += stream.plan is not plan
        plan = stream.plan
        threading.Event().wait(0.02)
    assert switches >= 2, switches  # the camera crossed the planner's margins: the look-ahead had work
    assert stream.made_ahead > 0 and stream.swapped > 0, (stream.made_ahead, stream.swapped)
    # Live jobs make their pieces' edges on the generator thread (look-ahead jobs' included).
    assert any(p.edges is not None for p in stream.pieces.values())
    assert any(p.edges is not None for p in stream.lookahead.pieces.values()) or not stream.lookahead.pieces
    done = run_live_until_complete(installed, bpy, obj)
    assert sum(len(o.data.polygons) for o in chunk_objects(bpy, obj)) == done.triangles
    obj.planet.live = False
    assert not orphan_meshes(bpy)


def test_live_settings_edit_replaces_chunks_and_discards_old_results(scene, installed, bpy_session):
    bpy = bpy_session
    obj = make_planet(bpy)
    make_camera(bpy, (0, 0, 340))
    run_live_until_complete(installed, bpy, obj)
    obj.planet.seed = 77
    stream = run_live_until_complete(installed, bpy, obj)
    assert stream.settings.noise.seed == 77
    assert all(m.key in stream.valid for m in stream.chunks.values())


def test_undo_and_redo_during_live_streaming(scene, installed, bpy_session):
    bpy = bpy_session
    live = ext(installed, "scene.live")
    obj = make_planet(bpy)
    make_camera(bpy, (0, 0, 340))
    obj.planet.live = True
    bpy.ops.ed.undo_push(message="planet")
    for _ in range(3):
        live.step(bpy.context.scene, bpy.context.window_manager)
    bpy.ops.ed.undo_push(message="streaming")
    bpy.ops.ed.undo()
    bpy.ops.ed.redo()
    bpy.ops.ed.undo()
    obj = next(o for o in bpy.data.objects if o.type == "EMPTY")
    obj.planet.live = True
    stream = run_live_until_complete(installed, bpy, obj)
    objects = chunk_objects(bpy, obj)
    assert sum(len(o.data.polygons) for o in objects) == stream.triangles
    assert len({o.name for o in objects}) == len(objects) and not orphan_meshes(bpy)


def test_file_reload_mid_generation_reuses_saved_chunks(scene, installed, bpy_session, tmp_path):
    bpy = bpy_session
    live = ext(installed, "scene.live")
    obj = make_planet(bpy)
    make_camera(bpy, (0, 0, 340))
    bpy.ops.planet.refresh()
    count = len(chunk_objects(bpy, obj))
    path = tmp_path / "planet.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    obj.planet.live = True
    live.step(bpy.context.scene, bpy.context.window_manager)  # a job is now in flight
    bpy.ops.wm.open_mainfile(filepath=str(path))
    obj = next(o for o in bpy.data.objects if o.type == "EMPTY")
    assert not obj.planet.live  # live mode is not saved
    assert ext(installed, "schedule.stream").existing_stream(obj.planet.uid) is None
    bpy.context.view_layer.objects.active = obj
    bpy.ops.planet.refresh()
    assert len(chunk_objects(bpy, obj)) == count and not orphan_meshes(bpy)


def test_switching_scenes_leaves_other_scenes_planets_alone(scene, installed, bpy_session):
    bpy = bpy_session
    live = ext(installed, "scene.live")
    obj = make_planet(bpy)
    make_camera(bpy, (0, 0, 340))
    obj.planet.live = True
    live.step(bpy.context.scene, bpy.context.window_manager)
    other = bpy.data.scenes.new("Other")
    bpy.context.window.scene = other
    assert live.step(other, bpy.context.window_manager) is False  # nothing live there
    bpy.context.window.scene = scene
    stream = run_live_until_complete(installed, bpy, obj)
    assert sum(len(o.data.polygons) for o in chunk_objects(bpy, obj)) == stream.triangles


def test_disabling_the_addon_mid_generation(scene, installed, bpy_session):
    import addon_utils

    bpy = bpy_session
    live = ext(installed, "scene.live")
    obj = make_planet(bpy, rings=4)
    make_camera(bpy, (0, 0, 320))
    obj.planet.live = True
    live.step(bpy.context.scene, bpy.context.window_manager)
    api = ext(installed, "gpu.api")
    threads = [w._thread for w in api._shared.values()]
    assert threads and all(t.is_alive() for t in threads)  # generating now
    addon_utils.disable(installed.__name__, default_set=True)
    try:
        assert not any(t.is_alive() for t in threads) and not api._shared
        assert not orphan_meshes(bpy)
    finally:
        addon_utils.enable(installed.__name__, default_set=True)
