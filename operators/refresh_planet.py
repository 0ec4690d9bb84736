import bpy

from ..scene.refresh import is_planet, refresh_planet


class PLANET_OT_refresh(bpy.types.Operator):
    """Plan, generate and stream the planet's chunks for the scene camera, until complete"""

    bl_idname = "planet.refresh"
    bl_label = "Refresh Planet"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        return is_planet(context.active_object)

    def execute(self, context):
        obj = context.active_object
        wm = context.window_manager
        wm.progress_begin(0, 100)
        try:
            report = refresh_planet(obj, context.scene, progress=lambda f: wm.progress_update(int(100 * f)))
        except ValueError as exc:
            self.report({"ERROR"}, f"Invalid planet settings: {exc}")
            return {"CANCELLED"}
        finally:
            wm.progress_end()
        self.report({"INFO"}, report.message())
        return {"FINISHED"}
