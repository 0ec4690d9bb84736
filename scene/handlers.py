"""Persistent app handlers: render-time LOD, live re-planning, and cleanup after file loads, undo,
and deleted planets. All run on the main thread."""

from __future__ import annotations

import contextlib

import bpy
from bpy.app.handlers import persistent

from ..core.ownership import MATERIAL_POINTERS, SHELL_POINTERS, SHELL_PROP, UID_PROP
from ..gpu.api import cancel_all_jobs, shared_cache
from ..material.look import update_look
from ..material.surface import upgrade_surface
from ..properties.planet import SETTINGS_LISTENERS
from ..properties.preferences import CACHE_LISTENERS
from ..schedule.stream import all_streams, existing_stream, forget, forget_all
from . import live
from .disk_cache import apply_disk_cache
from .pixel_footprint import apply_pixel_angle
from .planets import is_planet
from .refresh import refresh_planet
from .region_objects import adopt_tagged_data, remove_planet_data, remove_staged_meshes

_animation_render = False  # an animation render is running: frame_change_post builds each frame
_suspended = 0  # > 0 while an operator steps through frames only to read the camera
_object_count = -1  # len(bpy.data.objects) at the last orphan scan


def _planets(scene) -> list:
    """The scene's planets that renders build: not those converted to meshes."""
    return [o for o in scene.objects if is_planet(o) and not o.planet.converted]


def _complete_for_frame(scene, depsgraph) -> None:
    """Build every planet of the scene for this frame's camera, deterministically."""
    for obj in _planets(scene):
        cache = shared_cache()
        hits, misses = (cache.hits, cache.misses) if cache is not None else (0, 0)
        try:
            report = refresh_planet(obj, scene, deterministic=True, depsgraph=depsgraph, render=True)
        except ValueError as exc:
            print(f"Voxel Planets: {obj.name} not generated: {exc}")
            continue
        if bpy.app.background:  # a render job's log (a farm task's): what each frame built, and from where
            line = f"Voxel Planets: {obj.name}, frame {scene.frame_current}: {report.message()}"
            if cache is not None:
                line += (f"; disk cache: {cache.hits - hits} read, {cache.misses - misses} generated"
                         + (f" ({cache.problem})" if cache.problem else ""))
            print(line)


@persistent
def on_frame_change(scene, depsgraph=None):
    # frame_change_post hands over the depsgraph evaluated for the new frame: during an animation
    # render that is the render depsgraph, the only place the camera is already at this frame (it
    # runs after render_pre and before the frame renders).
    global _animation_render
    if _suspended:
        return
    rendering = depsgraph is not None and depsgraph.mode == "RENDER"
    _animation_render = _animation_render or rendering
    if bpy.app.background or rendering:
        _complete_for_frame(scene, depsgraph)
    elif live.live_planets(scene):
        live.ensure_timer()


@contextlib.contextmanager
def suspended():
    """Frame changes inside this block build nothing (a camera-path bake reads cameras only)."""
    global _suspended
    _suspended += 1
    try:
        yield
    finally:
        _suspended -= 1


@persistent
def on_render_pre(scene, *args):
    # Still renders (F12, -f N) fire no frame change of their own; animation frames are built by
    # on_frame_change instead, since render_pre comes before the frame is evaluated.
    apply_disk_cache(scene)  # the scene rendered may keep its chunks elsewhere (a farm's shared folder)
    apply_pixel_angle(scene, _planets(scene))
    if not _animation_render:
        _complete_for_frame(scene, bpy.context.evaluated_depsgraph_get())


@persistent
def on_render_end(scene, *args):
    global _animation_render
    _animation_render = False
    if not bpy.app.background:  # back to the viewport's detail, on the timer
        for obj in _planets(scene):
            if obj.planet.render_detail_differs:
                live.settings_changed(obj)


@persistent
def on_depsgraph_update(scene, depsgraph=None):
    _remove_chunks_of_deleted_planets()
    if not bpy.app.background and live.live_planets(scene):
        live.ensure_timer()


def _remove_staged_meshes() -> None:
    """Meshes the look-ahead filled but did not show yet: never saved, never left behind."""
    for stream in all_streams():
        stream.staged.clear()
    remove_staged_meshes()


@persistent
def on_save_pre(*args):
    _remove_staged_meshes()


@persistent
def on_load_post(*args):
    """A new file: its chunk objects are data like any other; what we remembered is not."""
    global _object_count
    cancel_all_jobs()
    _remove_staged_meshes()
    forget_all()
    apply_disk_cache()  # the file's scene may name its own cache folder
    _object_count = -1
    for obj in bpy.data.objects:
        if is_planet(obj):
            adopt_tagged_data(obj)
            upgrade_surface(obj)
            update_look(obj)  # shells a file saved without (or an older version made) come back


@persistent
def on_undo_redo(*args):
    # Undo restores region meshes to an older state: rewrite them from what each planet shows.
    _remove_staged_meshes()
    for stream in all_streams():
        stream.rewrite_all = True
    _remove_chunks_of_deleted_planets()
    _regenerate_changed_planets()


def _regenerate_changed_planets() -> None:
    """Undo and redo can change a planet's settings (a stamp, a stroke, a slider): in the interface
    the live timer regenerates what changed, as after any edit; in background mode the next refresh."""
    from .live import settings_changed

    for obj in bpy.data.objects:
        if not is_planet(obj):
            continue
        stream = existing_stream(obj.planet.uid)
        try:
            planet, _ = obj.planet.to_settings()
        except ValueError:
            continue
        if stream is not None and stream.settings is not None and stream.settings != planet:
            settings_changed(obj, immediate=True)


def _give_duplicates_their_own_uid() -> None:
    """Shift+D copies a planet with its uid: the copy gets a fresh one, so the two never share chunks."""
    import uuid

    by_uid: dict[str, list] = {}
    for o in bpy.data.objects:
        if is_planet(o):
            by_uid.setdefault(o.planet.uid, []).append(o)
    for uid, planets in by_uid.items():
        if len(planets) < 2:
            continue
        owners = {o.parent for o in bpy.data.objects if o.get(UID_PROP) == uid and o.parent is not None}
        keep = next((p for p in planets if p in owners), min(planets, key=lambda p: p.name))
        for planet in planets:
            if planet is not keep:
                copied = [o for o in planet.children if o.get(UID_PROP) == uid or o.get(SHELL_PROP) == uid]
                if copied:
                    bpy.data.batch_remove(copied)
                _own_copy(planet.planet, uuid.uuid4().hex)
                update_look(planet)  # its own shells, now


def _own_copy(props, uid: str) -> None:
    """A duplicated planet's settings point at the original's data: it gets its own chunk collection
    and shells (made at its next refresh) and copies of the materials, so the artist's edits carry over
    and deleting either planet leaves the other's look intact."""
    props.uid = uid
    props.chunk_collection = None
    for pointer in SHELL_POINTERS:
        setattr(props, pointer, None)
    for pointer in MATERIAL_POINTERS.values():
        mat = getattr(props, pointer)
        if mat is not None:
            copy = mat.copy()
            copy[UID_PROP] = uid
            setattr(props, pointer, copy)


def _remove_chunks_of_deleted_planets() -> None:
    global _object_count
    count = len(bpy.data.objects)
    if count == _object_count:
        return
    _give_duplicates_their_own_uid()
    for obj in bpy.data.objects:
        if is_planet(obj) and obj.planet.surface_material is None:
            update_look(obj)  # appended, or made by a script: the look the regions are written with
    _object_count = count = len(bpy.data.objects)
    planets = {o.planet.uid for o in bpy.data.objects if is_planet(o)}
    orphaned = {o[UID_PROP] for o in bpy.data.objects if UID_PROP in o and o[UID_PROP] not in planets}
    orphaned |= {c[UID_PROP] for c in bpy.data.collections if UID_PROP in c and c[UID_PROP] not in planets}
    orphaned |= {o[SHELL_PROP] for o in bpy.data.objects if SHELL_PROP in o and o[SHELL_PROP] not in planets}
    for uid in orphaned:
        remove_planet_data(uid)
        forget(uid)
    if orphaned:
        _object_count = len(bpy.data.objects)


HANDLERS = (
    ("frame_change_post", on_frame_change),
    ("render_pre", on_render_pre),
    ("render_complete", on_render_end),
    ("render_cancel", on_render_end),
    ("depsgraph_update_post", on_depsgraph_update),
    ("load_post", on_load_post),
    ("save_pre", on_save_pre),
    ("undo_post", on_undo_redo),
    ("redo_post", on_undo_redo),
)


def register_handlers() -> None:
    for name, fn in HANDLERS:
        getattr(bpy.app.handlers, name).append(fn)
    SETTINGS_LISTENERS.append(live.settings_changed)
    CACHE_LISTENERS.append(apply_disk_cache)
    apply_disk_cache()


def unregister_handlers() -> None:
    for name, fn in HANDLERS:
        handlers = getattr(bpy.app.handlers, name)
        while fn in handlers:
            handlers.remove(fn)
    while live.settings_changed in SETTINGS_LISTENERS:
        SETTINGS_LISTENERS.remove(live.settings_changed)
    while apply_disk_cache in CACHE_LISTENERS:
        CACHE_LISTENERS.remove(apply_disk_cache)
    live.stop_timer()
