import bpy

from ..scene.planets import active_planet, has_planet
from ..scene.region_objects import remove_planet_chunks
from ..schedule.stream import existing_stream, forget


class PLANET_OT_clear(bpy.types.Operator):
    """Remove the planet's generated chunks (its settings stay on the Empty)"""

    bl_idname = "planet.clear"
    bl_label = "Clear Chunks"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        return has_planet(cls, context)

    def execute(self, context):
        obj = active_planet(context)
        obj.planet.live = False
        stream = existing_stream(obj.planet.uid)
        if stream is not None and stream.job is not None:
            stream.job.cancel()
        removed = remove_planet_chunks(obj)
        forget(obj.planet.uid)
        self.report({"INFO"}, f"Removed {removed} chunk objects")
        return {"FINISHED"}
