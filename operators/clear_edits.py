import bpy

from ..properties.edits import stored_edits
from ..scene.planets import active_planet, has_live_planet
from ..scene.sculpt import truncate_edits


class PLANET_OT_clear_edits(bpy.types.Operator):
    """Remove every sculpt edit of the planet (undoable); only the chunks they reached are rebuilt"""

    bl_idname = "planet.clear_edits"
    bl_label = "Clear Edits"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        if not has_live_planet(cls, context):
            return False
        if not len(stored_edits(active_planet(context).planet)):
            cls.poll_message_set("The planet has no sculpt edits")
            return False
        return True

    def invoke(self, context, event):
        return context.window_manager.invoke_confirm(self, event)

    def execute(self, context):
        obj = active_planet(context)
        count = len(stored_edits(obj.planet))
        try:
            truncate_edits(obj, 0, scene=context.scene if bpy.app.background or context.window is None else None)
        except ValueError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        self.report({"INFO"}, f"Removed {count} edits")
        return {"FINISHED"}
