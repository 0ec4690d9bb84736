import uuid

import bpy
from bpy.props import BoolProperty, FloatProperty

from ..core.settings import PlanetSettings
from ..scene.refresh import refresh_planet


class PLANET_OT_add(bpy.types.Operator):
    """Add a voxel planet at the 3D cursor"""

    bl_idname = "planet.add"
    bl_label = "Voxel Planet"
    bl_options = {"REGISTER", "UNDO"}

    radius: FloatProperty(name="Radius", default=PlanetSettings().radius, min=1e-3, soft_min=10.0, soft_max=1e7,
                          unit="LENGTH")
    generate: BoolProperty(name="Generate", description="Generate chunks around the camera now",
                           default=True)

    @classmethod
    def poll(cls, context):
        return context.mode == "OBJECT" and context.scene is not None

    def execute(self, context):
        obj = bpy.data.objects.new("Planet", None)
        obj.empty_display_type = "SPHERE"
        obj.empty_display_size = self.radius
        obj.location = context.scene.cursor.location
        props = obj.planet
        props.is_planet = True
        props.uid = uuid.uuid4().hex
        props.radius = self.radius
        try:
            props.to_settings()
        except ValueError as exc:
            bpy.data.objects.remove(obj)
            self.report({"ERROR"}, f"Invalid planet settings: {exc}")
            return {"CANCELLED"}
        context.collection.objects.link(obj)
        # Render handlers build chunks for each frame; Blender requires a locked UI for that.
        context.scene.render.use_lock_interface = True
        for other in context.view_layer.objects.selected:
            other.select_set(False)
        obj.select_set(True)
        context.view_layer.objects.active = obj
        if self.generate:
            report = refresh_planet(obj, context.scene)
            self.report({"INFO"}, report.message())
        return {"FINISHED"}


def menu_func(self, context):
    self.layout.operator(PLANET_OT_add.bl_idname, icon="WORLD")
