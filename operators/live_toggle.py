import bpy

from ..scene import live
from ..scene.planets import active_planet, has_live_planet


class PLANET_OT_live_toggle(bpy.types.Operator):
    """Keep the planet's chunks following the viewer (camera or viewport) as it moves"""

    bl_idname = "planet.live_toggle"
    bl_label = "Live"
    bl_options = {"REGISTER"}

    @classmethod
    def poll(cls, context):
        return has_live_planet(cls, context)

    def execute(self, context):
        props = active_planet(context).planet
        if not props.live and bpy.app.background:
            self.report({"ERROR"}, "Live mode needs Blender's interface (timers never run in background "
                                   "mode); use planet.refresh, which completes synchronously")
            return {"CANCELLED"}
        props.live = not props.live
        if props.live:
            live.ensure_timer()
        return {"FINISHED"}
