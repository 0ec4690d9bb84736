import bpy
from bpy.props import BoolProperty, EnumProperty, IntProperty

from ..bake import available_memory_bytes, estimate_uniform_bake, refine_union, uniform_chunks, weld_chunks
from ..gpu.api import shared_worker
from ..lod import plan as pure_plan
from ..lod import transition_masks
from ..scene import handlers
from ..scene.bake_writer import bake_base_colour, baked_collection, baked_material, write_baked, write_baked_ocean
from ..scene.planets import active_planet, has_planet
from ..scene.region_objects import chunk_collection
from ..scene.viewer import viewer_position
from ..schedule.stream import existing_stream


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
    bake_image: BoolProperty(name="Bake Colour to Image", description="With UVs: Cycles-bake the base colour "
                             "into a packed image, for game engines", default=False)
    image_size: IntProperty(name="Image Size", default=1024, min=64, max=16384)

    @classmethod
    def poll(cls, context):
        return has_planet(cls, context)

    def invoke(self, context, event):
        self.frame_start, self.frame_end = context.scene.frame_start, context.scene.frame_end
        return context.window_manager.invoke_props_dialog(self)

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
        layout.prop(self, "uvs")
        if self.uvs:
            layout.prop(self, "bake_image")
            if self.bake_image:
                layout.prop(self, "image_size")

    def execute(self, context):
        obj = active_planet(context)
        try:
            planet, lod = obj.planet.to_settings(render=self.source != "SHOWN")  # what it shows is the viewport's
        except ValueError as exc:
            self.report({"ERROR"}, f"Invalid planet settings: {exc}")
            return {"CANCELLED"}
        if self.source == "UNIFORM":
            tris, size = estimate_uniform_bake(planet, self.level)
            available = available_memory_bytes()
            if size > 0.8 * available:
                self.report({"ERROR"}, f"A uniform bake at voxel {planet.voxel_size * 2 ** self.level:g} needs "
                                       f"about {size / 2**30:.1f} GB for {tris:,} triangles; "
                                       f"{available / 2**30:.1f} GB are available. Use a higher level.")
                return {"CANCELLED"}
            keys = uniform_chunks(planet, self.level)
        elif self.source == "CAMERA_PATH":
            if context.scene.camera is None:
                self.report({"ERROR"}, "A camera-path bake needs a scene camera")
                return {"CANCELLED"}
            keys = self._path_keys(context, obj, planet, lod)
        else:
            stream = existing_stream(obj.planet.uid)
            if stream is None or not stream.chunks or stream.settings != planet:
                self.report({"ERROR"}, "The planet shows no up-to-date chunks: refresh it first")
                return {"CANCELLED"}
            keys = sorted(stream.chunks)
        keys = sorted(keys)
        masks = transition_masks(keys)  # mixed levels join through transition cells, without cracks
        meshes = shared_worker().generate(keys, planet, transitions=[masks[k] for k in keys])
        groups = {}
        for mesh in meshes:
            groups.setdefault(mesh.key.level if self.split_levels else None, []).append(mesh)
        collection = baked_collection(obj)
        material = baked_material(obj)
        triangles = 0
        for level, group in sorted(groups.items(), key=lambda kv: -1 if kv[0] is None else kv[0]):
            welded = weld_chunks(group)
            name = f"{obj.name} Mesh" if level is None else f"{obj.name} Mesh L{level}"
            baked = write_baked(obj, collection, name, welded, planet, self.uvs, material)
            if self.uvs and self.bake_image:
                bake_base_colour(context, baked, self.image_size)
            triangles += welded.triangle_count
        write_baked_ocean(obj, collection)
        obj.planet.live = False
        obj.planet.converted = True  # renders and frame changes generate nothing for it any more
        chunks = chunk_collection(obj, create=False)
        if chunks is not None:  # hidden, not deleted: Restore Live Planet brings it back
            chunks.hide_viewport = chunks.hide_render = True
        ocean = obj.planet.ocean_object
        if ocean is not None:
            ocean.hide_viewport = ocean.hide_render = True
        self.report({"INFO"}, f"Converted {len(keys)} chunks into {len(groups)} meshes, {triangles:,} triangles")
        return {"FINISHED"}

    def _path_keys(self, context, obj, planet, lod):
        scene = context.scene
        current = scene.frame_current
        plans = []
        with handlers.suspended():  # no per-frame refresh while we only read the camera
            for frame in range(self.frame_start, self.frame_end + 1, self.frame_step):
                scene.frame_set(frame)
                viewer = viewer_position(obj, scene, context.evaluated_depsgraph_get())
                plans.append(pure_plan(viewer, planet, lod))
            scene.frame_set(current)
        return refine_union(plans, planet)
