"""Look-ahead (schedule/lookahead.py): the forecast agrees with the planner, and a camera moving
steadily gets exactly the geometry it gets without look-ahead, with its switches served from chunks
and region meshes made ahead, and no staged mesh left behind or saved."""

import numpy as np
import pytest
from helpers import chunk_objects, ext, make_camera, make_planet, orphan_meshes, tall_planet


def test_forecast_matches_what_the_planner_switches_to(installed):
    lod = ext(installed, "lod")
    settings = ext(installed, "core.settings")
    planet = tall_planet(settings, voxel_size=8.0)
    lod_settings = settings.LodSettings(rings=2, hysteresis=0.25)
    planner = lod.Planner()
    planner.update((0.0, 0.0, 330.0), planet, lod_settings)
    path = [(37.0 * k, 11.0 * k, 330.0 - 5.0 * k) for k in range(1, 40)]
    state = (planner.centre, planner.plan, planner.version)
    first = planner.plan
    forecast = planner.forecast(path, planet, lod_settings)
    assert (planner.centre, planner.plan, planner.version) == state  # forecasting changes nothing
    soon = planner.forecast(path, planet, lod_settings, limit=2)
    assert soon == forecast[:2]
    switches, last = [], planner.plan
    for index, viewer in enumerate(path, 1):
        plan = planner.update(viewer, planet, lod_settings)
        if plan is not last:
            switches.append((index, plan))
            last = plan
    assert len(switches) >= 3 and forecast == switches
    # The plans forecast last are the very objects update() switched to, and plans share key objects
    # (fewer objects for the cycle collector: see lod/planner.keys_from_arrays).
    assert all(f is s for (_, f), (_, s) in zip(soon, switches[:2]))
    shared = {k: k for k in switches[0][1]}
    assert sum(1 for k in first if shared.get(k) is k) == len(first & switches[0][1]) > 0
    culled = settings.LodSettings(rings=2, frustum_culling=True)
    assert lod.Planner().forecast(path, planet, lod_settings) == []  # nothing planned yet
    planner.update(path[-1], planet, culled)
    assert planner.forecast(path, planet, culled) == []  # the future frustum is unknown


def test_a_held_switch_keeps_the_viewer_inside_the_finest_level(installed):
    """A switch may be held while the viewer is up to GRACE_CHUNKS past the planner's margin, but never
    so long that it leaves the level-0 cube (half-width: rings), unless the planner's own margin does."""
    la, settings = ext(installed, "schedule.lookahead"), ext(installed, "core.settings")
    lod = ext(installed, "lod")
    for rings in range(1, 13):
        lod_settings = settings.LodSettings(rings=rings)
        margin = lod.snap_step(rings) / 2 + lod_settings.hysteresis
        limit = la.hold_limit(lod_settings)
        assert margin <= limit <= max(margin, rings)
        assert limit == min(margin + la.GRACE_CHUNKS, rings) or limit == margin
    assert la.hold_limit(settings.LodSettings(rings=8)) == 2 + 0.25 + la.GRACE_CHUNKS  # 2.75 chunks inside


def test_chunks_are_made_region_by_region(installed):
    """The look-ahead's work lists group chunks by region (so regions complete one after another and
    can be filled while the rest are made): each region's keys together, regions in the order of their
    first key, keys in their order within a region, nothing lost or added."""
    work, regions = ext(installed, "schedule.work_lists"), ext(installed, "core.regions")
    keys = [(0, 0, 0, 0), (0, 5, 0, 0), (1, 1, 1, 0), (0, 9, 9, 0), (0, 1, 1, 0),
            (0, 6, 2, 0), (1, 0, 0, 0), (0, 2, 3, 1)]
    out = work.region_by_region(keys)
    assert sorted(out) == sorted(keys)
    of = [regions.region_of(k) for k in out]
    order = list(dict.fromkeys(regions.region_of(k) for k in keys))
    assert list(dict.fromkeys(of)) == order  # regions in the order of their first key
    assert all(of.index(r) + of.count(r) - 1 == len(of) - 1 - of[::-1].index(r) for r in order)  # contiguous
    for r in order:
        assert [k for k in out if regions.region_of(k) == r] == [k for k in keys if regions.region_of(k) == r]


def region_digests(bpy, obj) -> dict:
    out = {}
    for o in chunk_objects(bpy, obj):
        me = o.data
        co = np.zeros(len(me.vertices) * 3, np.float32)
        me.vertices.foreach_get("co", co)
        tri = np.zeros(len(me.loops), np.int32)
        me.loops.foreach_get("vertex_index", tri)
        height = np.zeros(len(me.vertices), np.float32)
        me.attributes["height"].data.foreach_get("value", height)
        out[o["voxel_planet_region"]] = (co.tobytes(), tri.tobytes(), height.tobytes(), tuple(o.location))
    return out


def over_the_ground(x: float, y: float) -> tuple[float, float, float]:
    """Where a camera 330 from the centre (30 over the ground) is after flying (x, y) along its sphere
    from over the pole: it keeps its height, so the finest levels stay on the ground it flies over."""
    arc, heading = np.hypot(x, y) / 330.0, np.arctan2(y, x)
    return (330.0 * np.sin(arc) * np.cos(heading), 330.0 * np.sin(arc) * np.sin(heading), 330.0 * np.cos(arc))


def fly(bpy, installed, lookahead: bool, frames: int = 14, step=(30.0, 0.0)):
    refresh, frame_loop = ext(installed, "scene.refresh"), ext(installed, "scene.frame_loop")
    stream_mod = ext(installed, "schedule.stream")
    bpy.ops.wm.read_homefile(use_empty=True)
    obj = make_planet(bpy, rings=2)
    cam = make_camera(bpy, (0, 0, 330))
    scene = bpy.context.scene
    (frame_loop.refresh_frame if lookahead else refresh.refresh_planet)(obj, scene)
    shown, prefetched = [], 0
    for frame in range(1, frames + 1):
        cam.location = over_the_ground(step[0] * frame, step[1] * frame)
        bpy.context.view_layer.update()
        report = (frame_loop.refresh_frame if lookahead else refresh.refresh_planet)(obj, scene)
        prefetched += report.prefetched
        shown.append(region_digests(bpy, obj))
        assert not orphan_meshes(bpy)
    return obj, stream_mod.existing_stream(obj.planet.uid), shown, prefetched


def fly_on_until_staged(bpy, installed, obj, stream, first: int) -> None:
    """Keep flying: a switch frame, or one right after, stages nothing."""
    frame_loop, cam = ext(installed, "scene.frame_loop"), bpy.context.scene.camera
    for frame in range(first, first + 8):
        if stream.staged:
            return
        cam.location = over_the_ground(30.0 * frame, 0.0)
        bpy.context.view_layer.update()
        frame_loop.refresh_frame(obj, bpy.context.scene)


def test_a_moving_camera_gets_the_same_geometry_served_ahead(scene, installed, bpy_session, tmp_path):
    bpy = bpy_session
    staged_prop = ext(installed, "core.ownership").STAGED_PROP
    max_hold = ext(installed, "schedule.lookahead").MAX_HOLD_FRAMES
    frames = 6 + 2 * max_hold  # long enough for switches held back to come
    _, _, plain, none_ahead = fly(bpy, installed, lookahead=False, frames=frames)
    obj, stream, ahead, prefetched = fly(bpy, installed, lookahead=True, frames=frames)
    assert none_ahead == 0
    # Region by region (positions, triangles, attributes) the same geometry in the same order; a switch
    # may come a few frames late while what it needs is still being made (Lookahead.hold).
    switches_plain = [i for i in range(1, len(plain)) if plain[i] != plain[i - 1]]
    switches_ahead = [i for i in range(1, len(ahead)) if ahead[i] != ahead[i - 1]]
    assert len(switches_plain) >= 2  # the plan switched a few times
    settled = [i for i in switches_plain if i < len(plain) - max_hold]  # the look-ahead run made those too
    assert len(settled) >= 2 and len(switches_ahead) >= len(settled)
    assert [ahead[i] for i in switches_ahead] == [plain[i] for i in switches_plain[: len(switches_ahead)]]
    assert ahead[0] == plain[0] and all(0 <= a - p <= max_hold for a, p in zip(switches_ahead, switches_plain))
    assert sum(a - p for a, p in zip(switches_ahead, switches_plain)) <= stream.lookahead.holds  # only holds delay
    assert all(a in plain for a in ahead)  # nothing shown that the plain run does not show
    assert prefetched > 0 and stream.swapped > 0  # switches took chunks and region meshes made ahead
    surface = ext(installed, "material.surface").surface_material(obj)
    regions = [o for o in chunk_objects(bpy, obj) if "voxel_planet_region" in o]
    assert regions and all(o.data.materials[:] == [surface] for o in regions)  # staged meshes came with it
    fly_on_until_staged(bpy, installed, obj, stream, frames + 1)
    assert stream.staged and all(bpy.data.meshes.get(name) for name, *_ in stream.staged.values())
    bpy.ops.wm.save_as_mainfile(filepath=str(tmp_path / "ahead.blend"))
    assert not [m for m in bpy.data.meshes if m.get(staged_prop)] and not stream.staged  # never saved
    bpy.ops.wm.open_mainfile(filepath=str(tmp_path / "ahead.blend"))
    assert not [m for m in bpy.data.meshes if m.get(staged_prop)] and not orphan_meshes(bpy)


def out_and_back(bpy, installed, made: list, keep_recent: bool) -> dict:
    """Fly out 12 frames and back, then stand. What the way back made again (made: the generator's
    jobs as (keys, transitions), appended to by the caller's hook) of the (key, transition mask)
    meshes shown before, what it switched in, and the regions shown at the start and at the end."""
    frame_loop = ext(installed, "scene.frame_loop")
    stream_mod = ext(installed, "schedule.stream")
    bpy.ops.wm.read_homefile(use_empty=True)
    obj = make_planet(bpy, rings=2)
    cam = make_camera(bpy, (0, 0, 330))
    scene = bpy.context.scene
    frame_loop.refresh_frame(obj, scene)
    stream = stream_mod.existing_stream(obj.planet.uid)
    if not keep_recent:
        stream.store.recent_chunks = 0
    start = region_digests(bpy, obj)
    shown = {(k, m.transitions) for k, m in stream.chunks.items()}
    path = [30.0 * f for f in range(1, 13)]
    for xs in (path, path[-2::-1] + [0.0] * 5):
        made.clear()
        shown_before, switched, taken = set(shown), 0, 0
        for x in xs:
            cam.location = (x, 0.0, 330.0)
            bpy.context.view_layer.update()
            report = frame_loop.refresh_frame(obj, scene)
            switched, taken = switched + report.built, taken + report.prefetched + report.recalled
            shown |= {(k, m.transitions) for k, m in stream.chunks.items()}
    assert not orphan_meshes(bpy)
    again = [item for keys, masks in made for item in zip(keys, masks) if item in shown_before]
    return {"again": len(again), "switched": switched, "taken": taken,
            "recalled": stream.store.recalled, "start": start, "end": region_digests(bpy, obj)}


def test_a_camera_coming_back_is_shown_what_was_made_on_the_way_out(scene, installed, bpy_session, monkeypatch):
    """Scrubbing back: the meshes of chunks shown before wait in the look-ahead's store, so the way
    back makes none of them again (only the look-ahead's guesses past the turn, never shown), and
    shows what the way out showed."""
    bpy = bpy_session
    worker = ext(installed, "gpu.api").shared_worker()
    made = []
    submit = worker.submit
    monkeypatch.setattr(worker, "submit", lambda keys, planet, **k: made.append(
        (list(keys), list(k.get("transitions") or [0] * len(keys)))) or submit(keys, planet, **k))
    without = out_and_back(bpy, installed, made, keep_recent=False)
    kept = out_and_back(bpy, installed, made, keep_recent=True)
    assert kept["switched"] == without["switched"] > 20  # the same switch back, in both
    assert without["recalled"] == 0 and without["again"] >= kept["switched"]  # made again without them
    assert kept["again"] == 0 and kept["recalled"] >= kept["switched"] == kept["taken"]  # none, with them
    assert kept["end"] == kept["start"] == without["end"] == without["start"]  # the same regions


def test_switches_close_together_become_one(scene, installed, bpy_session):
    """A camera flying diagonally to the grid crosses the x and y margins a frame or two apart: the
    look-ahead prepares the later plan and holds the first switch until it, so the intermediate plan
    is never built or shown, and what is shown is what the plain run shows at that plan."""
    bpy = bpy_session
    _, _, plain, _ = fly(bpy, installed, lookahead=False, frames=20, step=(30.0, 26.0))
    obj, stream, ahead, prefetched = fly(bpy, installed, lookahead=True, frames=20, step=(30.0, 26.0))

    def distinct(frames):
        out = [frames[0]]
        for f in frames[1:]:
            if f != out[-1]:
                out.append(f)
        return out

    plain_states, ahead_states = distinct(plain), distinct(ahead)
    assert stream.lookahead.merges >= 1 and prefetched > 0
    assert all(state in plain_states for state in ahead_states)  # only what the plain run shows
    positions = [plain_states.index(state) for state in ahead_states]
    assert positions == sorted(positions) and positions[0] == 0  # in the same order
    skipped = set(range(positions[-1] + 1)) - set(positions)
    assert skipped  # an intermediate plan merged away: never shown
    assert not orphan_meshes(bpy)


@pytest.mark.parametrize("how", ["clear", "delete"])
def test_staged_meshes_go_with_the_planet(scene, installed, bpy_session, how):
    bpy = bpy_session
    staged_prop = ext(installed, "core.ownership").STAGED_PROP
    obj, stream, _, _ = fly(bpy, installed, lookahead=True, frames=10)
    fly_on_until_staged(bpy, installed, obj, stream, 11)
    jobs = list(stream.store.jobs)
    assert [m for m in bpy.data.meshes if m.get(staged_prop)] and jobs
    if how == "clear":
        bpy.context.view_layer.objects.active = obj
        assert bpy.ops.planet.clear() == {"FINISHED"}
    else:
        bpy.data.objects.remove(obj)
        bpy.context.view_layer.update()
    assert not [m for m in bpy.data.meshes if m.get(staged_prop)] and not orphan_meshes(bpy)
    assert all(job.handle.cancelled for job in jobs)  # the look-ahead jobs in flight went with the stream


def test_a_camera_that_stops_drops_what_was_staged(scene, installed, bpy_session):
    bpy = bpy_session
    staged_prop = ext(installed, "core.ownership").STAGED_PROP
    frame_loop = ext(installed, "scene.frame_loop")
    obj, stream, _, _ = fly(bpy, installed, lookahead=True, frames=10)
    fly_on_until_staged(bpy, installed, obj, stream, 11)
    assert stream.staged
    for _ in range(2):  # the camera stands still: no forecast, so nothing staged would be swapped in
        frame_loop.refresh_frame(obj, bpy.context.scene)
    assert not stream.staged and not [m for m in bpy.data.meshes if m.get(staged_prop)]
    assert not orphan_meshes(bpy)


@pytest.mark.slow
def test_a_job_still_running_when_the_camera_jumps_or_the_settings_change(scene, installed, bpy_session):
    """The last look-ahead job runs on after its refresh: whatever comes next (a switch, a one-off
    refresh after a jump, new settings) takes it in first, and nothing stale reaches the screen."""
    bpy = bpy_session
    refresh, frame_loop = ext(installed, "scene.refresh"), ext(installed, "scene.frame_loop")
    obj, stream, _, _ = fly(bpy, installed, lookahead=True, frames=6)
    assert stream.lookahead._jobs  # made during the last frame, not waited for
    far = (-180.0, 60.0, 280.0)  # past the hysteresis: both runs plan afresh for it
    bpy.context.scene.camera.location = far
    bpy.context.view_layer.update()
    refresh.refresh_planet(obj, bpy.context.scene)
    jumped = region_digests(bpy, obj)
    assert not stream.lookahead._jobs and not orphan_meshes(bpy)
    plain_obj, _, _, _ = fly(bpy, installed, lookahead=False, frames=6)
    bpy.context.scene.camera.location = far
    bpy.context.view_layer.update()
    refresh.refresh_planet(plain_obj, bpy.context.scene)
    assert region_digests(bpy, plain_obj) == jumped

    obj, stream, _, _ = fly(bpy, installed, lookahead=True, frames=6)
    assert stream.lookahead._jobs
    old_meshes = list(stream.store.meshes.values())
    obj.planet.amplitude = 25.0  # every chunk changes: the job's meshes are for the old terrain
    frame_loop.refresh_frame(obj, bpy.context.scene)
    edited = region_digests(bpy, obj)
    planet, _ = obj.planet.to_settings()
    assert stream.store.settings == planet
    kept = list(stream.store.meshes.values()) + list(stream.chunks.values())
    assert old_meshes and not any(a is b for a in old_meshes for b in kept)  # old terrain neither shown nor kept
    plain_obj, _, _, _ = fly(bpy, installed, lookahead=False, frames=6)
    plain_obj.planet.amplitude = 25.0
    refresh.refresh_planet(plain_obj, bpy.context.scene)
    assert region_digests(bpy, plain_obj) == edited


@pytest.mark.slow
def test_a_frame_out_of_time_queues_its_job_behind_the_running_one(scene, installed, bpy_session, monkeypatch):
    """A frame never waits for the look-ahead past its deadline: the job runs on, the frame's own job
    queues behind it (never more than MAX_JOBS in flight, so the generator never idles between them),
    and what is shown is still only what the plain run shows, switches served from the jobs' chunks."""
    bpy = bpy_session
    la, frame_loop = ext(installed, "schedule.lookahead"), ext(installed, "scene.frame_loop")
    monkeypatch.setattr(frame_loop, "LOOKAHEAD_WAIT_UNTIL_S", -1.0)  # every deadline already past
    in_flight = []
    prefetch = la.Lookahead.prefetch

    def counted(self, *args, **kwargs):
        prefetch(self, *args, **kwargs)
        in_flight.append(len(self._jobs))

    monkeypatch.setattr(la.Lookahead, "prefetch", counted)
    # Whether a job is still running when the next frame looks depends on the machine's load: two of
    # every three looks are answered "still running", so a job always runs on into a later frame.
    handle_cls = ext(installed, "gpu.jobs").JobHandle
    wait, looks = handle_cls.wait, [0]

    def busy(self, until):
        looks[0] += 1
        return False if looks[0] % 3 else wait(self, until)

    monkeypatch.setattr(handle_cls, "wait", busy)
    _, _, plain, _ = fly(bpy, installed, lookahead=False, frames=24)
    obj, stream, ahead, prefetched = fly(bpy, installed, lookahead=True, frames=24)
    assert in_flight and max(in_flight) == la.MAX_JOBS  # a job queued behind one still running
    assert all(a in plain for a in ahead) and ahead[0] == plain[0]
    assert prefetched > 0 and stream.swapped > 0
    assert not orphan_meshes(bpy)


def test_a_chain_of_close_switches_holds_through_all_of_them(installed):
    """Three forecast switches a few frames apart become one (the last), and every plan merged away
    is kept for hold: the planner may switch to the first or the second, and neither was prepared."""
    la, settings = ext(installed, "schedule.lookahead"), ext(installed, "core.settings")
    planet = tall_planet(settings, voxel_size=8.0)
    lod = settings.LodSettings(rings=4)
    ahead = la.Lookahead()
    ahead._viewers = [(0.0, 0.0, 0.0)] * la.HORIZON_STEPS  # the viewer stays well inside the grace
    first, second, third = frozenset({1}), frozenset({2}), frozenset({3})
    switches = [(2, first), (5, second), (8, third)]
    merged = ahead._merge_close(switches, (0, 0, 0), planet, lod)
    assert switches == [(8, third)]
    assert len(merged) == 2 and merged[0] is first and merged[1] is second
    apart = [(2, first), (2 + la.MERGE_FRAMES + 1, second)]  # too far apart: both stay
    assert ahead._merge_close(apart, (0, 0, 0), planet, lod) == () and len(apart) == 2


def test_the_pieces_made_with_jobs_are_kept_no_longer_than_the_store_keeps_meshes(installed):
    """Region pieces come with every job's chunks (made on the generator thread); like the store's
    meshes they are bounded, oldest dropped first, whether or not staging ever asks for them."""
    from types import SimpleNamespace

    store_mod, settings = ext(installed, "schedule.store"), ext(installed, "core.settings")
    planet = tall_planet(settings, voxel_size=8.0)
    store = store_mod.MeshStore(capacity=4)
    store.reset_for(planet)

    class Handle:
        def __init__(self, job_id):
            self.job_id = job_id

        def collect_prepared(self):
            first = 3 * self.job_id
            return [], [SimpleNamespace(source=SimpleNamespace(key=k)) for k in range(first, first + 3)]

    worker = object()
    store.jobs = [store_mod.StoreJob(worker, Handle(job_id), planet, frozenset()) for job_id in range(3)]
    assert store.gather(worker) and not store.jobs
    assert list(store.pieces) == [5, 6, 7, 8]  # the newest 4 of the 9 made
    other = tall_planet(settings, voxel_size=4.0)
    store.jobs = [store_mod.StoreJob(worker, Handle(7), other, frozenset())]  # made for settings since changed
    assert store.gather(worker) and list(store.pieces) == [5, 6, 7, 8]
