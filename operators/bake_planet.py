import time

import bpy
from bpy.props import BoolProperty, EnumProperty, IntProperty

from ..bake import LevelWelders, available_memory_bytes, estimate_uniform_bake, refine_union, uniform_chunks
from ..gpu.api import shared_worker
from ..lod import plan as pure_plan
from ..lod import transition_masks
from ..material.shells import shell_objects
from ..scene import handlers
from ..scene.bake_writer import (
    bake_base_colour,
    baked_collection,
    baked_material,
    conversion_name,
    remove_conversion,
    write_baked,
    write_baked_shells,
)
from ..scene.planets import active_planet, has_planet
from ..scene.refresh import viewer_position
from ..scene.region_objects import chunk_collection
from ..schedule.stream import existing_stream
from . import modal_work

# Conversions running in the interface, by planet uid: their progress (0-1), for the panel.
CONVERTING: dict[str, float] = {}


class PLANET_OT_bake(bpy.types.Operator):
    """Convert the planet into permanent meshes, with their own materials, that no planet operation
    touches again; the live planet is hidden until restored"""

    bl_idname = "planet.bake"
    bl_label = "Convert Planet to Mesh"
    bl_options = {"REGISTER", "UNDO"}

    source: EnumProperty(
        name="Source", description="Which chunks to bake",
        items=[("SHOWN", "What It Shows", "The chunks the planet shows now, with their LOD"),
               ("UNIFORM", "Uniform", "The whole planet at one voxel size, without LOD"),
               ("CAMERA_PATH", "Camera Path", "Every chunk the camera's LOD needs over the frame range")],
        default="SHOWN")
    split_levels: BoolProperty(name="One Mesh per Level", description="A mesh per LOD level instead of one",
                               default=False)
    level: IntProperty(name="Level", description="Uniform bake: voxel size is the planet's times 2^level",
                       default=1, min=0, max=20)
    frame_start: IntProperty(name="Start", default=1)
    frame_end: IntProperty(name="End", default=250)
    frame_step: IntProperty(name="Step", default=5, min=1)
    uvs: BoolProperty(name="UVs", description="Unwrap with xatlas (charts packed into 0-1) for export",
                      default=False)
    bake_image: BoolProperty(name="Bake Color to Image", description="With UVs: Cycles-bake the base color "
                             "into a packed image, for game engines", default=False)
    image_size: IntProperty(name="Image Size", default=1024, min=64, max=16384)
    replace_previous: BoolProperty(
        name="Replace Previous Conversion", description="Delete the planet's previous conversion (its "
        "objects, meshes and materials) and put this one in its place; off: keep both, under distinct names",
        default=False)

    @classmethod
    def poll(cls, context):
        return has_planet(cls, context)

    def draw(self, context):
        layout = self.layout
        layout.prop(self, "source")
        if self.source == "UNIFORM":
            layout.prop(self, "level")
            try:
                planet, _ = active_planet(context).planet.to_settings(render=True)
            except ValueError as exc:
                layout.label(text=str(exc), icon="ERROR")
                return
            tris, size = estimate_uniform_bake(planet, self.level)
            layout.label(text=f"Voxel {planet.voxel_size * 2 ** self.level:g}: about {tris:,} triangles, "
                              f"{size / 2**20:,.0f} MB")
        elif self.source == "CAMERA_PATH":
            row = layout.row(align=True)
            for name in ("frame_start", "frame_end", "frame_step"):
                row.prop(self, name)
        if self.source != "UNIFORM":
            layout.prop(self, "split_levels")
        if active_planet(context).planet.converted_collection is not None:
            layout.prop(self, "replace_previous")
        layout.prop(self, "uvs")
        if self.uvs:
            layout.prop(self, "bake_image")
            if self.bake_image:
                layout.prop(self, "image_size")

    def invoke(self, context, event):
        self.frame_start, self.frame_end = context.scene.frame_start, context.scene.frame_end
        self._interactive = not bpy.app.background and context.window is not None
        return context.window_manager.invoke_props_dialog(self)

    def execute(self, context):
        """Synchronous for scripts and background mode; from the dialog, the work runs modal: the
        camera path is planned a few frames a tick and the chunks made on the generator thread, with
        progress in the status bar, and Esc cancels with nothing made."""
        obj = active_planet(context)
        try:
            planet, lod = obj.planet.to_settings(render=self.source != "SHOWN")  # what it shows is the viewport's
        except ValueError as exc:
            self.report({"ERROR"}, f"Invalid planet settings: {exc}")
            return {"CANCELLED"}
        error = self._refusal(context, obj, planet)
        if error:
            self.report({"ERROR"}, error)
            return {"CANCELLED"}
        self._obj, self._uid, self._planet, self._lod = obj, obj.planet.uid, planet, lod
        if getattr(self, "_interactive", False):
            return self._start_modal(context)
        if self.source == "CAMERA_PATH":
            plans = [self._plan_frame(context, frame) for frame in self._frames()]
            self._restore_frame(context)
            keys = refine_union(plans, planet)
        else:
            keys = self._fixed_keys(obj, planet)
        self._submit(keys)
        try:
            for meshes in self._job.batches():  # each batch welds while the next generates
                self._welders.add(meshes)
        except RuntimeError as exc:
            self.report({"ERROR"}, f"Conversion failed, nothing was made: {exc}")
            return {"CANCELLED"}
        finally:
            self._job = None
        return self._write(context, self._keys, self._welders)

    def _refusal(self, context, obj, planet) -> str | None:
        """Why this conversion cannot start, or None."""
        if self.source == "UNIFORM":
            tris, size = estimate_uniform_bake(planet, self.level)
            available = available_memory_bytes()
            if size > 0.8 * available:
                return (f"A uniform conversion at voxel {planet.voxel_size * 2 ** self.level:g} needs about "
                        f"{size / 2**30:.1f} GB for {tris:,} triangles; {available / 2**30:.1f} GB are "
                        f"available. Use a higher 'Level'.")
        elif self.source == "CAMERA_PATH":
            if context.scene.camera is None:
                return "A camera-path conversion needs a scene camera"
            self._current_frame = context.scene.frame_current
        else:
            stream = existing_stream(obj.planet.uid)
            if stream is None or not stream.chunks or stream.settings != planet:
                return "The planet shows no up-to-date chunks: refresh it first"
        return None

    def _fixed_keys(self, obj, planet):
        if self.source == "UNIFORM":
            return uniform_chunks(planet, self.level)
        return list(existing_stream(obj.planet.uid).chunks)

    def _frames(self) -> range:
        return range(self.frame_start, self.frame_end + 1, self.frame_step)

    def _plan_frame(self, context, frame: int):
        """The LOD plan of the camera at `frame` (reading the camera only: no refresh on the way)."""
        scene = context.scene
        with handlers.suspended():
            scene.frame_set(frame)
            viewer = viewer_position(self._obj, scene, context.evaluated_depsgraph_get())
        return pure_plan(viewer, self._planet, self._lod)

    def _restore_frame(self, context) -> None:
        with handlers.suspended():  # back where the artist was, without building for it on the way
            context.scene.frame_set(self._current_frame)

    # -- modal ----------------------------------------------------------------------------------
    def _start_modal(self, context):
        self._plans, self._todo_frames, self._job, self._keys = [], list(self._frames()), None, None
        if self.source != "CAMERA_PATH":
            self._submit(self._fixed_keys(self._obj, self._planet))
        CONVERTING[self._uid] = 0.0
        modal_work.begin(self, context, "Converting the planet to mesh… Esc to cancel")
        return {"RUNNING_MODAL"}

    def _submit(self, keys) -> None:
        self._keys = sorted(keys)
        masks = transition_masks(self._keys)  # mixed levels join through transition cells, without cracks
        self._welders = LevelWelders(self.split_levels)
        self._job = shared_worker().submit(self._keys, self._planet, transitions=[masks[k] for k in self._keys])

    def modal(self, context, event):
        if event.type == "ESC":
            self._stop(context)
            self.report({"INFO"}, "Conversion cancelled: nothing was made")
            return {"CANCELLED"}
        if event.type != "TIMER":
            return {"PASS_THROUGH"}
        if self._job is None:  # planning the camera path, a few frames a tick
            until = time.perf_counter() + 0.03
            while self._todo_frames and time.perf_counter() < until:
                self._plans.append(self._plan_frame(context, self._todo_frames.pop(0)))
            done = len(self._plans) / max(1, len(self._plans) + len(self._todo_frames))
            self._progress(context, 0.2 * done)
            if not self._todo_frames:
                self._restore_frame(context)
                self._submit(refine_union(self._plans, self._planet))
            return {"PASS_THROUGH"}
        try:
            meshes, done = self._job.take()
        except RuntimeError as exc:
            self._job = None
            self._stop(context)
            self.report({"ERROR"}, f"Conversion failed, nothing was made: {exc}")
            return {"CANCELLED"}
        self._welders.add(meshes)  # a batch or two a tick, welded while the generator makes the next
        self._progress(context, 0.2 + 0.75 * self._welders.chunks / max(1, len(self._keys)))
        if not done:
            return {"PASS_THROUGH"}
        self._job = None
        self._stop(context)
        if self._obj.name not in bpy.data.objects or self._obj.planet.uid != self._uid:
            return {"CANCELLED"}  # the planet went meanwhile
        return self._write(context, self._keys, self._welders)

    def cancel(self, context):
        self._stop(context)

    def _progress(self, context, fraction: float) -> None:
        CONVERTING[self._uid] = fraction
        modal_work.progress(context, fraction)

    def _stop(self, context) -> None:
        if self._job is not None:
            self._job.cancel()
            self._job = None
        if self.source == "CAMERA_PATH" and self._todo_frames:
            self._restore_frame(context)
        CONVERTING.pop(self._uid, None)
        modal_work.end(self, context)

    # -- the result -----------------------------------------------------------------------------
    def _write(self, context, keys, welders: LevelWelders):
        obj, planet = self._obj, self._planet
        count = welders.groups
        self._welders = None
        previous = obj.planet.converted_collection
        kept = None
        if previous is not None and self.replace_previous:
            remove_conversion(previous)  # the artist asked: their earlier copy goes, this one takes its name
        elif previous is not None:
            kept = previous.name
        prefix = conversion_name(obj)
        collection = baked_collection(obj, prefix)
        material = baked_material(obj, prefix)
        triangles = 0
        for level, welded in welders.finish():  # welded one at a time, each let go once written
            name = prefix if level is None else f"{prefix} L{level}"
            baked = write_baked(obj, collection, name, welded, planet, self.uvs, material)
            if self.uvs and self.bake_image:
                bake_base_colour(context, baked, self.image_size)
            triangles += welded.triangle_count
        write_baked_shells(obj, collection)
        obj.planet.live = False
        obj.planet.converted = True  # renders and frame changes generate nothing for it any more
        chunks = chunk_collection(obj, create=False)
        if chunks is not None:  # hidden, not deleted: Restore Live Planet brings it back
            chunks.hide_viewport = chunks.hide_render = True
        for shell in shell_objects(obj.planet):
            shell.hide_viewport = shell.hide_render = True
        message = f"Converted {len(keys)} chunks into {count} meshes, {triangles:,} triangles, in {prefix}"
        if kept is not None:
            message += f"; the previous conversion {kept} is kept beside it ('Replace Previous Conversion' replaces it)"
        self.report({"INFO"}, message)
        return {"FINISHED"}
