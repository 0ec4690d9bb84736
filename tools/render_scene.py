"""The pieces of the pictures the tools render: a camera aimed at a point, a sun, a plain world."""

from __future__ import annotations


def add_camera(scene, location, target=(0.0, 0.0, 0.0), lens: float | None = None, clip_end: float | None = None):
    """A camera at `location` looking at `target`, made the scene's camera."""
    import bpy
    from mathutils import Vector

    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    if lens is not None:
        cam.data.lens = lens
    if clip_end is not None:
        cam.data.clip_end = clip_end
    scene.collection.objects.link(cam)
    scene.camera = cam
    cam.location = Vector(location)
    cam.rotation_euler = (Vector(target) - cam.location).to_track_quat("-Z", "Y").to_euler()
    return cam


def add_sun(scene, rotation_euler, energy: float = 3.0):
    import bpy

    sun = bpy.data.objects.new("Sun", bpy.data.lights.new("Sun", "SUN"))
    sun.data.energy = energy
    sun.rotation_euler = rotation_euler
    scene.collection.objects.link(sun)
    return sun


def plain_world(scene, color) -> None:
    """A world of one background color (node-based: a new world has no nodes before Blender 5.0)."""
    import bpy

    world = bpy.data.worlds.new("Space")
    if bpy.app.version < (5, 0, 0):  # always on from 5.0, where use_nodes is deprecated
        world.use_nodes = True
    world.node_tree.nodes["Background"].inputs["Color"].default_value = color
    scene.world = world


def sun_from(eye, angle_deg: float, tilt_deg: float = 0.0):
    """A sun's rotation that lights the origin from `angle_deg` away from the direction to `eye`
    (turned about the world's up, then tilted `tilt_deg` toward it)."""
    import math

    from mathutils import Matrix, Vector

    toward_eye = Vector(eye).normalized()
    light = Matrix.Rotation(math.radians(angle_deg), 3, "Z") @ toward_eye
    side = light.cross(Vector((0, 0, 1)))
    if side.length > 1e-6:
        light = Matrix.Rotation(math.radians(tilt_deg), 3, side.normalized()) @ light
    return (-light).to_track_quat("-Z", "Y").to_euler()


def film(scene, engine: str = "CYCLES") -> None:
    """Cycles on the CPU with denoising, AgX, PNG: how the tools' pictures are made."""
    scene.render.engine = engine
    scene.cycles.device = "CPU"
    scene.cycles.use_denoising = True
    scene.cycles.denoiser = "OPENIMAGEDENOISE"
    scene.view_settings.view_transform = "AgX"
    scene.view_settings.look = "None"
    scene.render.image_settings.file_format = "PNG"
