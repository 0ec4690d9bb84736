"""A new planet's first picture: a sun when the scene has none, a dark space background in place of
Blender's untouched factory world, and light that scatters more than once in the air. None of it
touches a scene the artist has set up."""

from __future__ import annotations

import math

import bpy
from mathutils import Matrix, Vector

from ..material.node_builder import with_nodes

# The sun lights the planet from this far around from the camera's side, and this far above it: the
# terminator crosses the disc, so the relief casts shadows, as in the README's picture.
SUN_FROM_VIEW_DEG = 75.0
SUN_TILT_DEG = 25.0
SUN_STRENGTH = 4.0  # W/m², Blender's unit for a sun: a bright day (the factory point light is 1000 W)
SPACE_COLOR = (0.0, 0.0, 0.0, 1.0)
# The factory startup file's world: one Background node of this grey, strength 1, into the output.
FACTORY_WORLD_GREY = 0.05087608844041824


# Cycles' volume bounces for the sky: with none (Blender's default) the air scatters sunlight once, and
# the sky from the ground is dusk-dark under a daylight sun; two bring the light scattered again, most
# of what a real sky adds (a clear sky's multiple scattering is about a third of its light).
SKY_VOLUME_BOUNCES = 2


def sky_light(scene) -> bool:
    """Let Cycles scatter light more than once in volumes, where the scene has Blender's default of
    none; returns whether it changed the scene."""
    cycles = getattr(scene, "cycles", None)
    if cycles is None or cycles.volume_bounces != 0:
        return False  # the artist chose a number (or the scene has no Cycles settings)
    cycles.volume_bounces = SKY_VOLUME_BOUNCES
    return True


def has_sun(scene) -> bool:
    return scene_sun(scene) is not None


def scene_sun(scene):
    """The scene's first sun lamp (by name), or None."""
    return next((o for o in sorted(scene.objects, key=lambda o: o.name) if o.type == "LIGHT" and o.data.type == "SUN"),
                None)


def sun_rotation(eye: Vector, centre: Vector) -> Matrix:
    """The rotation of a sun that lights `centre` from SUN_FROM_VIEW_DEG around from the direction to
    `eye` (turned about the world's up), raised SUN_TILT_DEG toward the up axis."""
    toward_eye = eye - centre
    if toward_eye.length < 1e-9:
        toward_eye = Vector((1.0, -1.0, 0.6))
    toward_eye.normalize()
    light = Matrix.Rotation(math.radians(SUN_FROM_VIEW_DEG), 3, "Z") @ toward_eye
    side = light.cross(Vector((0.0, 0.0, 1.0)))
    if side.length > 1e-6:
        light = Matrix.Rotation(math.radians(SUN_TILT_DEG), 3, side.normalized()) @ light
    return (-light).to_track_quat("-Z", "Y").to_matrix()


def add_sun(collection, planet_obj, eye: Vector, radius: float):
    """A sun named for the planet, lighting it at a pleasant angle to the view from `eye`. A sun's
    place does not light anything; it stands a radius beyond the planet on the lit side, where the
    artist finds it in the viewport."""
    light = bpy.data.lights.new(f"{planet_obj.name} Sun", "SUN")
    light.energy = SUN_STRENGTH
    light.angle = math.radians(0.53)  # the real sun's disc: crisp shadows
    sun = bpy.data.objects.new(f"{planet_obj.name} Sun", light)
    rotation = sun_rotation(eye, planet_obj.matrix_world.translation)
    sun.rotation_euler = rotation.to_euler()
    toward_sun = rotation @ Vector((0.0, 0.0, 1.0))  # a sun shines along its -Z
    sun.location = planet_obj.matrix_world.translation + toward_sun * 2.0 * radius
    collection.objects.link(sun)
    return sun


def is_factory_world(world) -> bool:
    """Whether `world` is Blender's factory startup world as it comes: nobody has lit with it."""
    if world is None or world.node_tree is None or world.library is not None:
        return False
    nodes = world.node_tree.nodes
    if sorted(n.bl_idname for n in nodes) != ["ShaderNodeBackground", "ShaderNodeOutputWorld"]:
        return False
    background = next(n for n in nodes if n.bl_idname == "ShaderNodeBackground")
    color, strength = background.inputs["Color"], background.inputs["Strength"]
    links = world.node_tree.links
    return (not color.is_linked and not strength.is_linked and len(links) == 1
            and links[0].from_node == background
            and all(math.isclose(c, FACTORY_WORLD_GREY, abs_tol=1e-6) for c in color.default_value[:3])
            and math.isclose(strength.default_value, 1.0))


def space_world(scene) -> bool:
    """Give a scene with no world, or the untouched factory one, a dark space background; returns
    whether it changed anything. The factory world is edited in place, so no unused world is left."""
    world = scene.world
    if world is None:
        world = with_nodes(bpy.data.worlds.new("Space"))
        scene.world = world
    elif not is_factory_world(world):
        return False
    background = next(n for n in world.node_tree.nodes if n.bl_idname == "ShaderNodeBackground")
    background.inputs["Color"].default_value = SPACE_COLOR
    world.color = SPACE_COLOR[:3]  # the viewport's solid-mode background follows it
    return True
