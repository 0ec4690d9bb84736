"""The first picture after *Add* in Blender's factory scene: a sun named for the planet and black space
where the scene has neither, nothing touched in a scene the artist lit, and the redo panel's options
to leave both alone."""

import numpy as np
import pytest
from helpers import ext


def render_luminance(bpy, scene, tmp_path, size=96):
    """The camera's picture as display-space luminance (rows top first), small and quick."""
    scene.render.engine = "CYCLES"
    scene.cycles.samples, scene.cycles.use_denoising = 4, False
    scene.render.film_transparent = False
    scene.render.resolution_x, scene.render.resolution_y, scene.render.resolution_percentage = size, size * 9 // 16, 100
    scene.render.image_settings.file_format, scene.render.image_settings.color_mode = "PNG", "RGB"
    scene.render.filepath = str(tmp_path / "first.png")
    bpy.ops.render.render(write_still=True)
    image = bpy.data.images.load(str(tmp_path / "first.png"))
    pixels = np.array(image.pixels[:]).reshape(size * 9 // 16, size, 4)[::-1]
    bpy.data.images.remove(image)
    return pixels[..., :3] @ np.array([0.2126, 0.7152, 0.0722])


def suns(scene):
    return [o for o in scene.objects if o.type == "LIGHT" and o.data.type == "SUN"]


@pytest.mark.render
def test_add_lights_the_factory_scene_against_space(factory_scene, installed, bpy_session, tmp_path):
    """The first picture after Add reads as the README's: sunlit ground against black space, not a
    murky globe lit by the factory grey (the factory point light ends up inside the planet)."""
    bpy = bpy_session
    scene = factory_scene
    assert bpy.ops.planet.add(radius=600.0) == {"FINISHED"}
    obj = bpy.context.active_object
    (sun,) = suns(scene)
    assert sun.name == f"{obj.name} Sun"
    from mathutils import Vector

    light_travel = sun.matrix_world.to_quaternion() @ Vector((0.0, 0.0, -1.0))
    to_camera = (scene.camera.matrix_world.translation - obj.matrix_world.translation).normalized()
    assert 0.1 < -light_travel.dot(to_camera) < 0.6  # from the camera's side, at an angle: a terminator shows
    to_sun = sun.matrix_world.translation - obj.matrix_world.translation
    planet, _ = obj.planet.to_settings()
    # It stands where it shines from, beyond the planet, where the artist finds it.
    assert to_sun.length > planet.outer_radius and to_sun.normalized().dot(-light_travel) > 0.99
    assert len(bpy.data.worlds) == 1 and scene.world.name == "World"  # edited in place: no unused world
    lum = render_luminance(bpy, scene, tmp_path)
    corners = np.concatenate([lum[:4, :4].ravel(), lum[:4, -4:].ravel(), lum[-4:, :4].ravel(), lum[-4:, -4:].ravel()])
    assert corners.mean() < 0.02  # space
    assert np.percentile(lum, 90) > 0.35  # the sunlit side is bright (about 0.23 under the grey world)


def test_add_leaves_a_scene_the_artist_lit_alone(factory_scene, installed, bpy_session):
    bpy = bpy_session
    scene = factory_scene
    artist_sun = bpy.data.objects.new("Key", bpy.data.lights.new("Key", "SUN"))
    scene.collection.objects.link(artist_sun)
    background = scene.world.node_tree.nodes["Background"]
    background.inputs["Color"].default_value = (0.2, 0.3, 0.5, 1.0)
    assert bpy.ops.planet.add(radius=600.0, generate=False) == {"FINISHED"}
    assert suns(scene) == [artist_sun]
    assert tuple(background.inputs["Color"].default_value) == pytest.approx((0.2, 0.3, 0.5, 1.0))


def test_add_can_leave_the_light_and_the_world_alone(factory_scene, installed, bpy_session):
    bpy = bpy_session
    scene = factory_scene
    grey = tuple(scene.world.node_tree.nodes["Background"].inputs["Color"].default_value)
    assert bpy.ops.planet.add(radius=600.0, generate=False, add_sun=False, space_world=False) == {"FINISHED"}
    assert not suns(scene)
    assert tuple(scene.world.node_tree.nodes["Background"].inputs["Color"].default_value) == grey


def test_add_lets_the_air_scatter_light_twice_unless_the_scene_says_otherwise(factory_scene, installed, bpy_session):
    """The factory scene's Cycles volume bounces (none) leave the sky seen from the ground dusk-dark
    under a daylight sun: Add sets two; a number the artist chose, or Sky Light off, stays."""
    bpy = bpy_session
    scene = factory_scene
    assert scene.cycles.volume_bounces == 0
    assert bpy.ops.planet.add(radius=600.0, generate=False) == {"FINISHED"}
    assert scene.cycles.volume_bounces == ext(installed, "scene.lighting").SKY_VOLUME_BOUNCES == 2
    scene.cycles.volume_bounces = 5
    assert bpy.ops.planet.add(radius=600.0, generate=False) == {"FINISHED"}
    assert scene.cycles.volume_bounces == 5
    scene.cycles.volume_bounces = 0
    assert bpy.ops.planet.add(radius=600.0, generate=False, sky_light=False) == {"FINISHED"}
    assert scene.cycles.volume_bounces == 0


@pytest.mark.render
def test_the_sun_shows_its_disc_where_it_shines_from(factory_scene, installed, bpy_session, tmp_path):
    """Cycles never shows a sun lamp to the camera: Add's space world carries the disc, tied to the lamp
    by drivers, so it follows the sun when the artist turns it, and it lights nothing by itself."""
    bpy = bpy_session
    from mathutils import Euler, Vector

    scene = factory_scene
    assert bpy.ops.planet.add(radius=600.0, generate=False) == {"FINISHED"}
    obj = bpy.context.active_object
    obj.location = (0.0, 0.0, -1e5)  # far below: the camera sees only the sky
    (sun,) = suns(scene)
    sun.data.angle = 0.05  # a wide disc: a few pixels at this size
    cam = scene.camera
    cam.data.angle = 0.5
    for direction in (Vector((0.3, -0.5, 0.8)), Vector((-0.7, 0.2, 0.4))):
        direction.normalize()
        sun.rotation_euler = (-direction).to_track_quat("-Z", "Y").to_euler()
        cam.rotation_euler = direction.to_track_quat("-Z", "Y").to_euler()
        bpy.context.view_layer.update()
        lum = render_luminance(bpy, scene, tmp_path, size=64)
        h, w = lum.shape
        assert lum[h // 2 - 1:h // 2 + 2, w // 2 - 1:w // 2 + 2].min() > 0.95  # the disc, at the centre
        assert np.percentile(lum, 90) < 0.02  # and nothing else: black space
    cam.rotation_euler = Euler((0.0, 0.0, 0.0))  # looking down -Z, away from the sun
    assert render_luminance(bpy, scene, tmp_path, size=64).max() < 0.02
    sun.data.energy = 0.0
    cam.rotation_euler = direction.to_track_quat("-Z", "Y").to_euler()
    assert render_luminance(bpy, scene, tmp_path, size=64).max() < 0.02  # the disc is the lamp's own light


def test_a_world_the_artist_made_gets_no_disc(factory_scene, installed, bpy_session):
    bpy = bpy_session
    scene = factory_scene
    scene.world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.7
    assert bpy.ops.planet.add(radius=600.0, generate=False) == {"FINISHED"}
    assert "Sun Disc" not in scene.world.node_tree.nodes
