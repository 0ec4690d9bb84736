"""Live mode: a timer keeps every live planet's chunks following its viewer while the GPU worker
generates in the background. Each tick spends at most about TICK_BUDGET_S of main-thread time: it
re-plans (cheap; hysteresis keeps it still), routes finished batches to their planets, drops old
chunks whose replacements are in, and rewrites region meshes until the budget is spent.
"""

from __future__ import annotations

import time
import traceback

import bpy

from ..gpu.api import shared_worker
from ..schedule.stream import existing_stream, stream_for
from .refresh import is_planet
from .scene_writer import write_regions
from .viewer import live_viewer

TICK_INTERVAL_S = 0.05
# One 60 Hz frame of main-thread time per tick of 50 ms: region writes are what a moving camera waits
# for (benchmarks/live.py), and the interface keeps two thirds of the main thread.
TICK_BUDGET_S = 0.016


def live_planets(scene) -> list:
    return [o for o in scene.objects if is_planet(o) and o.planet.live]


def settings_changed(planet_obj) -> None:
    """Property update callback: live planets pick the change up on the next tick."""
    if planet_obj is not None and planet_obj.planet.live:
        ensure_timer()


def ensure_timer() -> None:
    if not bpy.app.background and not bpy.app.timers.is_registered(tick):
        bpy.app.timers.register(tick, first_interval=0.0)


def stop_timer() -> None:
    if bpy.app.timers.is_registered(tick):
        bpy.app.timers.unregister(tick)


def tick():
    """The timer callback (also called directly by tests and benchmarks in background mode)."""
    try:
        return TICK_INTERVAL_S if step(bpy.context.scene, bpy.context.window_manager) else None
    except Exception:  # noqa: BLE001 - a failing tick must not kill live mode silently
        traceback.print_exc()
        return TICK_INTERVAL_S


def step(scene, window_manager, budget_s: float = TICK_BUDGET_S) -> bool:
    """One tick for the scene's live planets. Returns False when no planet is live any more."""
    deadline = time.perf_counter() + budget_s
    planets = live_planets(scene)
    if not planets:
        return False
    worker = shared_worker()
    for obj in planets:
        _plan(obj, scene, window_manager, worker)
    for result in worker.poll():
        stream = existing_stream(result.tag[0]) if isinstance(result.tag, tuple) else None
        if stream is None or result.tag != stream.tag:
            continue  # an old plan or old settings
        if result.error:
            stream.error = result.error.strip().splitlines()[-1]
        else:
            stream.touched |= stream.arrive(result.meshes)
        if result.done:
            stream.job_id = None
    for obj in planets:
        stream = stream_for(obj.planet.uid)
        stream.touched |= stream.drop_ready()
        if stream.touched or stream.rewrite_all:
            stream.touched = write_regions(obj, stream, stream.touched, deadline)
    _redraw_panels(window_manager)
    return True


def _plan(obj, scene, window_manager, worker) -> None:
    stream = stream_for(obj.planet.uid)
    try:
        planet, lod = obj.planet.to_settings()
    except ValueError as exc:
        stream.error = str(exc)
        return
    stream.error = None
    viewer = live_viewer(obj, scene, window_manager)
    plan = stream.planner.update(viewer, planet, lod)
    if stream.tag == stream.tag_for(planet, plan, lod.transition_cells):
        return
    if stream.job_id is not None:
        worker.cancel(stream.job_id)
    todo = stream.begin(plan, planet, viewer, lod.transition_cells)
    if todo:
        stream.job_id = worker.submit(todo, planet, tag=stream.tag, transitions=stream.transitions_for(todo))
    else:
        stream.job_id = None


def settings_error(planet_obj) -> str | None:
    """Why the planet's settings are invalid, for the panel; None when they are fine."""
    try:
        planet_obj.planet.to_settings()
    except ValueError as exc:
        return str(exc)
    return None


_estimates: dict = {}


def estimated_chunks(planet_obj) -> int:
    """Chunks the planet's plan holds for the scene camera (cached per settings and camera cell)."""
    from ..lod import plan

    stream = existing_stream(planet_obj.planet.uid)
    if stream is not None and stream.plan:
        return len(stream.plan)
    try:
        planet, lod = planet_obj.planet.to_settings()
    except ValueError:
        return 0
    scene = bpy.context.scene
    from .viewer import viewer_position

    viewer = viewer_position(planet_obj, scene)
    key = (planet, lod, tuple(round(v / (planet.voxel_size * 16)) for v in viewer))
    if key not in _estimates:
        if len(_estimates) > 64:
            _estimates.clear()
        _estimates[key] = len(plan(viewer, planet, lod))
    return _estimates[key]


def status_line(planet_obj) -> str:
    stream = existing_stream(planet_obj.planet.uid)
    if stream is None:
        return "No chunks yet"
    if stream.error:
        return f"Error: {stream.error}"
    return f"{len(stream.pending)} chunks pending · {stream.triangles:,} triangles"


def _redraw_panels(window_manager) -> None:
    for window in getattr(window_manager, "windows", ()):
        for area in window.screen.areas:
            if area.type in {"VIEW_3D", "PROPERTIES"}:
                area.tag_redraw()
