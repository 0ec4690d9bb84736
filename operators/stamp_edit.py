import bpy
from bpy.props import EnumProperty, FloatProperty, FloatVectorProperty, StringProperty
from mathutils import Vector

from ..properties.edits import OP_ITEMS, SHAPE_ITEMS
from ..scene.planets import active_planet, has_live_planet
from ..scene.sculpt import planet_length, planet_point, stamp

BRUSH_FIELDS = ("mode", "shape", "radius", "strength", "blend", "roughness")


class PLANET_OT_stamp(bpy.types.Operator):
    """Raise, dig or flatten the planet with one shape at the 3D cursor, an object or a given point;
    only the chunks it reaches are rebuilt"""

    bl_idname = "planet.stamp"
    bl_label = "Stamp"
    bl_options = {"REGISTER", "UNDO"}

    mode: EnumProperty(name="Mode", items=OP_ITEMS, default="ADD")
    shape: EnumProperty(name="Shape", items=SHAPE_ITEMS, default="SPHERE")
    source: EnumProperty(name="At", items=[
        ("CURSOR", "3D Cursor", "The 3D cursor (snap it to the surface first)"),
        ("OBJECT", "Object", "An object's location"),
        ("POINT", "Point", "The Location below, in world space (scripts and headless runs)")], default="CURSOR")
    target: StringProperty(name="Object", description="The object whose location the stamp is at")
    location: FloatVectorProperty(name="Location", subtype="TRANSLATION", size=3,
                                  description="World-space point of the stamp (At: Point)")
    end: FloatVectorProperty(name="End", subtype="TRANSLATION", size=3,
                             description="World-space second point of a capsule")
    radius: FloatProperty(name="Radius", default=40.0, min=0.0, unit="LENGTH")
    strength: FloatProperty(name="Strength", default=1.0, min=0.0, max=1.0, subtype="FACTOR")
    blend: FloatProperty(name="Blend", default=8.0, min=0.0, unit="LENGTH")
    roughness: FloatProperty(name="Roughness", description="Noise on the shape's surface (0: smooth)",
                             default=0.0, min=0.0, max=1.0, subtype="FACTOR")

    @classmethod
    def poll(cls, context):
        return has_live_planet(cls, context)

    def execute(self, context):
        brush = context.scene.planet_brush  # the panel's brush settings, unless the caller gave its own
        for name in BRUSH_FIELDS:
            if not self.properties.is_property_set(name):
                setattr(self, name, getattr(brush, name))
        obj = active_planet(context)
        try:
            world = self._world_point(context)
            end = world if self.shape != "CAPSULE" else self.end
            scene = context.scene if bpy.app.background or context.window is None else None
            count = stamp(obj, self.mode, planet_point(obj, world), planet_length(obj, self.radius), self.strength,
                          planet_length(obj, self.blend), self.shape, planet_point(obj, Vector(end)),
                          roughness=self.roughness, scene=scene)
        except ValueError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        self.report({"INFO"}, f"{count} edits on {obj.name}")
        return {"FINISHED"}

    def _world_point(self, context):
        if self.source == "CURSOR":
            return context.scene.cursor.location.copy()
        if self.source == "OBJECT":
            target = bpy.data.objects.get(self.target)
            if target is None:
                raise ValueError(f"Stamp object '{self.target}' does not exist")
            return target.matrix_world.translation.copy()
        return Vector(self.location)
