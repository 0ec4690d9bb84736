import bpy

from ..gpu.api import shared_cache
from ..scene.planets import active_planet, has_live_planet
from ..scene.refresh import BackgroundBuild, refresh_planet
from . import modal_work

# Refreshes running in the interface, by planet uid: the panel draws their progress.
RUNNING: dict[str, BackgroundBuild] = {}


class PLANET_OT_refresh(bpy.types.Operator):
    """Plan, generate and stream the planet's chunks for the scene camera, until complete. In the
    interface it generates in the background with progress in the status bar; Esc cancels and leaves
    the planet as it was"""

    bl_idname = "planet.refresh"
    bl_label = "Refresh Planet"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        if not has_live_planet(cls, context):
            return False
        if active_planet(context).planet.uid in RUNNING:
            cls.poll_message_set("The planet is being refreshed (Esc cancels)")
            return False
        return True

    def execute(self, context):
        """Synchronous: scripts, background mode and the redo panel."""
        obj = active_planet(context)
        wm = context.window_manager
        wm.progress_begin(0, 100)
        try:
            report = refresh_planet(obj, context.scene, progress=lambda f: wm.progress_update(int(100 * f)))
        except ValueError as exc:
            self.report({"ERROR"}, f"Invalid planet settings: {exc}")
            return {"CANCELLED"}
        finally:
            wm.progress_end()
        self._report(report)
        return {"FINISHED"}

    def invoke(self, context, event):
        if bpy.app.background or context.window is None:
            return self.execute(context)
        obj = active_planet(context)
        try:
            self._build = BackgroundBuild(obj, context.scene)
        except ValueError as exc:
            self.report({"ERROR"}, f"Invalid planet settings: {exc}")
            return {"CANCELLED"}
        self._uid = obj.planet.uid
        RUNNING[self._uid] = self._build
        modal_work.begin(self, context, f"Refreshing {obj.name}… Esc to cancel")
        return {"RUNNING_MODAL"}

    def modal(self, context, event):
        if event.type == "ESC":
            self._build.cancel()
            self._end(context)
            self.report({"INFO"}, "Refresh cancelled: the planet is as it was")
            return {"CANCELLED"}
        if event.type != "TIMER":
            return {"PASS_THROUGH"}
        modal_work.progress(context, self._build.fraction)
        if not self._build.finished():
            return {"PASS_THROUGH"}
        obj = next((o for o in bpy.data.objects if o.planet.is_planet and o.planet.uid == self._uid), None)
        if obj is None:  # deleted meanwhile: nothing to show
            self._build.cancel()
            self._end(context)
            return {"CANCELLED"}
        try:
            report = refresh_planet(obj, context.scene, prepared=self._build.meshes_for(obj))
        except (ValueError, RuntimeError) as exc:
            self._end(context)
            self.report({"ERROR"}, f"Refresh failed: {exc}")
            return {"CANCELLED"}
        self._end(context)
        self._report(report)
        return {"FINISHED"}

    def cancel(self, context):
        """Blender ends the operator (file load, quit): stop the job, leave the planet as it was."""
        self._build.cancel()
        self._end(context)

    def _end(self, context) -> None:
        RUNNING.pop(self._uid, None)
        modal_work.end(self, context)

    def _report(self, report) -> None:
        """The refresh's summary, and once, the disk cache's trouble where it has one (a full or
        read-only folder: the planet generates as it would without a cache)."""
        self.report({"INFO"} if report.triangles else {"WARNING"}, report.message())
        cache = shared_cache()
        if cache is not None and cache.problem and not cache.problem_shown:
            cache.problem_shown = True
            self.report({"WARNING"}, cache.problem)
