import bpy
from bpy.props import IntProperty, StringProperty

from ..scene.cache_fill import fill_cache, parse_frames


class PLANET_OT_fill_cache(bpy.types.Operator):
    """Generate into the disk cache every chunk the scene's frames need for their renders, so each
    frame (on this machine, or on a render farm's workers sharing the cache folder) reads them"""

    bl_idname = "planet.fill_cache"
    bl_label = "Fill Chunk Cache for Frames"

    frame_start: IntProperty(name="Start", description="First frame (-1: the scene's)", default=-1)
    frame_end: IntProperty(name="End", description="Last frame (-1: the scene's)", default=-1)
    frame_step: IntProperty(name="Step", default=1, min=1)
    frames: StringProperty(name="Frames", description="Frames as a render farm lists them ('1-30', "
                           "'3, 5-10'); empty: Start to End by Step", default="")

    def execute(self, context):
        scene = context.scene
        start = scene.frame_start if self.frame_start < 0 else self.frame_start
        end = scene.frame_end if self.frame_end < 0 else self.frame_end
        if not self.frames and end < start:
            self.report({"ERROR"}, f"End ({end}) is before Start ({start})")
            return {"CANCELLED"}
        try:
            frames = parse_frames(self.frames) if self.frames else range(start, end + 1, self.frame_step)
            report = fill_cache(scene, frames)
        except ValueError as exc:
            self.report({"ERROR"}, f"Chunk cache not filled: {exc}")
            return {"CANCELLED"}
        except RuntimeError as exc:  # the generator failed: what was made is kept, the rest is not
            self.report({"ERROR"}, f"Chunk cache not filled: {exc}")
            return {"CANCELLED"}
        self.report({"INFO"}, report.message())
        print(f"Voxel Planets: {report.message()}")  # a farm task's log
        return {"FINISHED"}
