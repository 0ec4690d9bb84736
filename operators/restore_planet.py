import bpy

from ..material.shells import shell_objects
from ..scene.planets import active_planet, has_planet


class PLANET_OT_restore(bpy.types.Operator):
    """Bring the live planet back after a conversion to mesh: its chunks show and render again. The
    converted meshes stay as they are"""

    bl_idname = "planet.restore"
    bl_label = "Restore Live Planet"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        if not has_planet(cls, context):
            return False
        if not active_planet(context).planet.converted:
            cls.poll_message_set("The planet is live: there is nothing to restore")
            return False
        return True

    def execute(self, context):
        props = active_planet(context).planet
        for data in (props.chunk_collection, *shell_objects(props)):
            if data is not None:
                data.hide_viewport = data.hide_render = False
        props.converted = False
        return {"FINISHED"}
