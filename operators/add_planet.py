import uuid

import bpy
from bpy.props import BoolProperty, FloatProperty

from ..core.settings import PlanetSettings
from ..scene.framing import frame_camera, frame_view
from ..scene.lighting import add_sun, has_sun, scene_sun, sky_light, space_world
from ..scene.refresh import refresh_planet
from ..scene.sun_disc import add_sun_disc


class PLANET_OT_add(bpy.types.Operator):
    """Add a voxel planet at the 3D cursor, framed in the view and the scene camera"""

    bl_idname = "planet.add"
    bl_label = "Voxel Planet"
    bl_options = {"REGISTER", "UNDO"}

    radius: FloatProperty(name="Radius", default=PlanetSettings().radius, min=1e-3, soft_min=10.0, soft_max=1e7,
                          unit="LENGTH")
    generate: BoolProperty(name="Generate", description="Generate chunks around the camera now",
                           default=True)
    frame_camera: BoolProperty(
        name="Frame Camera", description="Move the scene camera back and widen its clip range when it is "
        "inside the planet or cannot see all of it (off: leave the camera alone)", default=True)
    add_sun: BoolProperty(
        name="Add Sun", description="When the scene has no sun light, add one named for the planet, lighting "
        "it at an angle to the camera so its relief casts shadows", default=True)
    sky_light: BoolProperty(
        name="Sky Light", description="When the scene's Cycles volume bounces are Blender's default of none, "
        "let light scatter twice in the air, so the sky seen from the ground is as bright as daylight "
        "(renders of the air cost a little more)", default=True)
    space_world: BoolProperty(
        name="Space Background", description="When the scene's world is Blender's untouched factory grey "
        "(or there is none), make it dark space with the sun's disc in it; a world the artist set up is left "
        "alone", default=True)

    @classmethod
    def poll(cls, context):
        if context.mode != "OBJECT" or context.scene is None:
            cls.poll_message_set("Planets are added in Object Mode")
            return False
        return True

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
            planet, _ = props.to_settings()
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
        self._frame(context, obj, planet.outer_radius)
        self._light(context, obj, planet.outer_radius * max(obj.matrix_world.to_scale()))
        if self.generate:
            if not bpy.app.background and context.window is not None and not self.options.is_repeat:
                # The first build in the background, with progress and Esc (the Refresh operator).
                bpy.ops.planet.refresh("INVOKE_DEFAULT")
            else:
                report = refresh_planet(obj, context.scene)
                self.report({"INFO"}, report.message())
        return {"FINISHED"}

    def _frame(self, context, obj, outer_radius: float) -> None:
        """Make the new planet visible where the artist looks: the 3D view that ran the operator, and
        the scene camera's render."""
        context.view_layer.update()
        centre = obj.matrix_world.translation.copy()
        radius = outer_radius * max(obj.matrix_world.to_scale())
        space = getattr(context, "space_data", None)
        if space is not None and space.type == "VIEW_3D" and space.region_3d is not None:
            frame_view(space, space.region_3d, centre, radius)
        camera = context.scene.camera
        if self.frame_camera and camera is not None and camera.type == "CAMERA":
            render = context.scene.render
            aspect = (render.resolution_x * render.pixel_aspect_x) / max(1, render.resolution_y * render.pixel_aspect_y)
            if frame_camera(camera, centre, radius, aspect):
                context.view_layer.update()

    def _light(self, context, obj, radius: float) -> None:
        """A first picture that reads as the README's: sunlit against space, unless the artist lit it."""
        scene = context.scene
        if self.add_sun and not has_sun(scene):
            camera = scene.camera
            eye = camera.matrix_world.translation if camera is not None else obj.matrix_world.translation
            space = getattr(context, "space_data", None)
            if space is not None and space.type == "VIEW_3D" and space.region_3d is not None and camera is None:
                eye = space.region_3d.view_matrix.inverted().translation
            add_sun(context.collection, obj, eye, radius)
        sun = scene_sun(scene)
        if self.space_world and space_world(scene) and sun is not None:
            add_sun_disc(scene.world, sun)  # the world is the planet's own: the sun shows in it
        if self.sky_light:
            sky_light(scene)


def menu_func(self, context):
    self.layout.operator(PLANET_OT_add.bl_idname, icon="WORLD")
