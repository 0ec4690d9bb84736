import bpy

from ..gpu.api import shared_cache
from ..scene.disk_cache import apply_disk_cache


class PLANET_OT_clear_cache(bpy.types.Operator):
    """Remove every chunk kept in the disk cache in use (they are generated again when needed)"""

    bl_idname = "planet.clear_cache"
    bl_label = "Clear Chunk Cache"

    def execute(self, context):
        cache = shared_cache() or apply_disk_cache(context.scene)
        if cache is None:
            self.report({"INFO"}, "The disk cache is off: nothing to clear")
            return {"CANCELLED"}
        removed = cache.clear()
        self.report({"INFO"}, f"Removed {removed:,} cached chunks from {cache.folder}")
        return {"FINISHED"}
