import bpy
from bpy.props import EnumProperty

from ..material.shells import shell_objects
from ..scene.bake_writer import hide_conversion
from ..scene.planets import active_planet, has_planet


class PLANET_OT_restore(bpy.types.Operator):
    """Bring the live planet back after a conversion to mesh: its chunks show and render again, and the
    converted meshes are hidden (not deleted), so one planet shows"""

    bl_idname = "planet.restore"
    bl_label = "Restore Live Planet"
    bl_options = {"REGISTER", "UNDO"}

    hide_converted: EnumProperty(
        name="Converted Mesh", description="How the converted meshes are put away (they stay in the file)",
        items=[("HIDE", "Hide", "Disable the converted collection in viewports and renders"),
               ("EXCLUDE", "Exclude", "Exclude the converted collection from the view layers")],
        default="HIDE")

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
        converted = props.converted_collection
        if converted is not None:
            hide_conversion(converted, self.hide_converted)
            how = "excluded from the view layers" if self.hide_converted == "EXCLUDE" else "hidden"
            self.report({"INFO"}, f"{converted.name} {how}; delete it if you no longer need it")
        return {"FINISHED"}
